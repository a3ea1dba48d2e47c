// Seed aggregation: one rule, used by GET /api/points, the POINTS.csv seed rows and the bootstrap.
#include <algorithm>
#include <cmath>

#include "common/fit/fit.hpp"

namespace sj::fit {

namespace {

// A power of two near the largest finite |v|: sums of the values, or of their squares, divided by
// it cannot overflow however large the values (a stress error of 1e160 squared is inf; found by
// fuzz_points_csv). Dividing and multiplying by a power of two is exact in the normal range, so
// the results are bit for bit those of the unscaled sums wherever those neither overflowed nor
// underflowed.
double scale_of(const std::vector<double>& v) {
  double largest = 0;
  for (double x : v)
    if (std::isfinite(x)) largest = std::max(largest, std::fabs(x));
  if (largest == 0) return 1.0;
  int e = 0;
  std::frexp(largest, &e);        // 2^(e-1) <= largest < 2^e
  return std::ldexp(1.0, e - 1);  // finite: 2^e itself is inf for the largest doubles
}

// sqrt(sum v^2) over the finite values, without overflow.
double root_sum_squares(const std::vector<double>& v) {
  const double k = scale_of(v);
  double sum = 0;
  for (double x : v)
    if (std::isfinite(x)) sum += (x / k) * (x / k);
  return std::sqrt(sum) * k;
}

// Statistical error of a mean over seeds, sqrt(sum err^2) / n (no scatter term).
double stat_err(const std::vector<double>& errs) {
  return root_sum_squares(errs) / double(errs.size());
}

}  // namespace

SeedMean combine_seed_means(const std::vector<double>& means, const std::vector<double>& errs) {
  if (means.empty()) return {std::nan(""), std::nan("")};
  const double n = double(means.size());
  const double k = scale_of(means);
  double sum = 0;
  for (double m : means) sum += m / k;
  SeedMean c;
  c.mean = sum / n * k;
  const double stat = root_sum_squares(errs) / n;
  double scatter = 0;
  if (means.size() >= 2) {
    double ss = 0;
    for (double m : means) ss += ((m - c.mean) / k) * ((m - c.mean) / k);
    scatter = std::sqrt(ss / (n - 1)) / std::sqrt(n) * k;
  }
  // Seeds are independent samples of the same point: when they scatter more than their own error
  // bars say, the bars were too small (too few decorrelated blocks), so trust the scatter.
  c.err = std::max(stat, scatter);
  return c;
}

Point point_from_seeds(const Point& base, std::vector<SeedValue> seeds) {
  Point p;
  p.phi = base.phi, p.gamma_dot = base.gamma_dot, p.mu = base.mu, p.N = base.N;
  p.mu_text = base.mu_text;
  std::vector<double> S, S_err, P, P_err, both_S_err, both_P_err;
  double cov_sum = 0;
  bool cov_known = true;
  int both = 0;
  double jf_sum = 0, jf_weight = 0, eff_sum = 0;
  bool any_eff = false;
  for (const SeedValue& s : seeds) {
    const bool has_S = std::isfinite(s.S), has_P = std::isfinite(s.P);
    if (has_S) S.push_back(s.S), S_err.push_back(s.S_err);
    if (has_P) P.push_back(s.P), P_err.push_back(s.P_err);
    if (has_S && has_P) {
      ++both;
      both_S_err.push_back(std::isfinite(s.S_err) ? s.S_err : 0.0);
      both_P_err.push_back(std::isfinite(s.P_err) ? s.P_err : 0.0);
      if (std::isfinite(s.S_P_cov)) {
        cov_sum += s.S_P_cov;
      } else {
        cov_known = false;
      }
    }
    p.samples += s.samples;
    if (std::isfinite(s.jammed_fraction)) {
      const double w = s.samples > 0 ? double(s.samples) : 1.0;
      jf_sum += s.jammed_fraction * w;
      jf_weight += w;
    }
    if (std::isfinite(s.samples_effective)) any_eff = true;
    eff_sum += std::isfinite(s.samples_effective) ? s.samples_effective : double(s.samples);
  }
  const SeedMean cS = combine_seed_means(S, S_err), cP = combine_seed_means(P, P_err);
  p.S = cS.mean, p.S_err = cS.err, p.P = cP.mean, p.P_err = cP.err;
  p.S_P_cov = std::nan("");
  if (both > 0 && cov_known) {
    // The seeds' own covariance of the mean, as a correlation, carried over to the combined errors
    // (which the scatter may have enlarged): the correlation is what one trajectory fixes.
    const double n = double(both);
    const double sS = stat_err(both_S_err), sP = stat_err(both_P_err);
    const double rho =
        sS > 0 && sP > 0 ? std::clamp(cov_sum / (n * n) / (sS * sP), -1.0, 1.0) : 0.0;
    p.S_P_cov = rho * p.S_err * p.P_err;
  }
  p.jammed_fraction = jf_weight > 0 ? jf_sum / jf_weight : std::nan("");
  p.samples_effective = any_eff ? eff_sum : std::nan("");
  p.seeds = std::move(seeds);
  return p;
}

}  // namespace sj::fit
