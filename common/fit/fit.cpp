// fit(): option and point validation, the data window, dispatch to the model, and the bootstrap.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "common/fit/fit_engine.hpp"
#include "common/fit/models.hpp"
#include "common/fit/registry.hpp"
#include "common/fit/stability.hpp"

namespace sj::fit {

namespace detail {

double box_side(double phi, long long N) {
  constexpr double kMeanSigma2 = (0.49 + 0.64 + 0.81 + 1.0) / 4;  // species 0.7, 0.8, 0.9, 1.0
  return std::sqrt(double(N) * (M_PI / 4) * kMeanSigma2 / phi);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace detail

using detail::fmt;

// NaN means "missing" (skipped by the model that needs it); anything else must be in range.
std::optional<Error> check_point(const Point& p) {
  auto bad = [](double v) { return std::isinf(v); };
  if (bad(p.phi) || (std::isfinite(p.phi) && !(p.phi > 0 && p.phi < 1)))
    return Error{"phi", "must be in (0, 1), got " + fmt(p.phi)};
  if (bad(p.gamma_dot) || p.gamma_dot < 0) return Error{"gamma_dot", "must be >= 0, got " + fmt(p.gamma_dot)};
  if (bad(p.mu) || p.mu < 0) return Error{"mu", "must be >= 0, got " + fmt(p.mu)};
  if (p.N < 0) return Error{"N", "must be >= 0"};
  if (bad(p.S)) return Error{"S", "must be finite"};
  if (bad(p.P)) return Error{"P", "must be finite"};
  if (bad(p.S_err) || p.S_err < 0) return Error{"S_err", "must be >= 0, got " + fmt(p.S_err)};
  if (bad(p.P_err) || p.P_err < 0) return Error{"P_err", "must be >= 0, got " + fmt(p.P_err)};
  if (bad(p.jammed_fraction) || p.jammed_fraction < 0 || p.jammed_fraction > 1)
    return Error{"jammed_fraction", "must be in [0, 1], got " + fmt(p.jammed_fraction)};
  if (p.samples < 0) return Error{"samples", "must be >= 0"};
  if (bad(p.samples_effective) || p.samples_effective < 0)
    return Error{"samples_effective", "must be >= 0, got " + fmt(p.samples_effective)};
  if (bad(p.S_P_cov)) return Error{"S_P_cov", "must be finite"};
  // Cauchy-Schwarz: a covariance beyond S_err * P_err is a correlation above 1.
  if (std::isfinite(p.S_P_cov) && std::isfinite(p.S_err) && std::isfinite(p.P_err) &&
      std::fabs(p.S_P_cov) > p.S_err * p.P_err * (1 + 1e-9))
    return Error{"S_P_cov", "|S_P_cov| = " + fmt(std::fabs(p.S_P_cov)) +
                                " exceeds S_err * P_err = " + fmt(p.S_err * p.P_err) +
                                " (a correlation beyond 1)"};
  return std::nullopt;
}

namespace {

std::optional<Error> validate_options(const FitOptions& o, const ModelInfo& m) {
  auto range_ok = [](const std::pair<double, double>& r) {
    return std::isfinite(r.first) && std::isfinite(r.second) && r.first <= r.second;
  };
  if (o.phi_range && !range_ok(*o.phi_range))
    return Error{"phi_range", "must be two finite numbers LO <= HI"};
  if (o.gamma_dot_range && (!range_ok(*o.gamma_dot_range) || o.gamma_dot_range->first < 0))
    return Error{"gamma_dot_range", "must be two finite numbers 0 <= LO <= HI"};
  if (o.bootstrap < 0 || o.bootstrap > 100000) return Error{"bootstrap", "must be in [0, 100000]"};
  if (o.phi_J && !(std::isfinite(*o.phi_J) && *o.phi_J > 0 && *o.phi_J < 1))
    return Error{"phi_J", "must be in (0, 1)"};
  if (o.phi_J_err && !(std::isfinite(*o.phi_J_err) && *o.phi_J_err >= 0))
    return Error{"phi_J_err", "must be finite and >= 0"};
  if (o.corrections && !m.corrections)
    return Error{"corrections", "the " + m.name + " model has no corrections to scaling"};
  if (o.correction_omega && !o.corrections)
    return Error{"correction_omega", "fixes omega of the corrections to scaling: enable them"};
  if (o.correction_omega && !(std::isfinite(*o.correction_omega) && *o.correction_omega >= 0.05 &&
                              *o.correction_omega <= 4))
    return Error{"correction_omega", "must be in [0.05, 4]"};
  return m.check_options(o);
}

bool in_window(const Point& p, const FitOptions& o) {
  if (o.phi_range && !(p.phi >= o.phi_range->first && p.phi <= o.phi_range->second)) return false;
  if (o.gamma_dot_range &&
      !(p.gamma_dot >= o.gamma_dot_range->first && p.gamma_dot <= o.gamma_dot_range->second))
    return false;
  return true;
}

// One resample. With seeds known, seeds are the unit: each point keeps its phi, gamma_dot, mu, N
// and draws its seeds with replacement, rebuilt by point_from_seeds (a point with one seed stays as
// it is). Without seeds, the points are drawn with replacement within each stratum of the model
// (each N, rate or mu keeps its number of points, so no resample loses a whole system size).
std::vector<Point> resample(const std::vector<Point>& pts, bool by_seed,
                            const std::map<double, std::vector<size_t>>& strata,
                            std::mt19937& rng) {
  std::vector<Point> re;
  re.reserve(pts.size());
  if (by_seed) {
    for (const Point& p : pts) {
      if (p.seeds.size() < 2) {
        re.push_back(p);
        continue;
      }
      std::vector<SeedValue> drawn;
      for (size_t k = 0; k < p.seeds.size(); ++k) drawn.push_back(p.seeds[rng() % p.seeds.size()]);
      re.push_back(point_from_seeds(p, std::move(drawn)));
    }
    return re;
  }
  for (const auto& [key, members] : strata) {
    for (size_t k = 0; k < members.size(); ++k) re.push_back(pts[members[rng() % members.size()]]);
  }
  return re;
}

// Refits each resample from scratch (its own start); the spread of the refitted values is the
// bootstrap error. Seeded mt19937 (whose output the standard fixes): reproducible.
void bootstrap(const std::vector<Point>& pts, const FitOptions& o, const ModelInfo& m,
               FitResult& r) {
  FitOptions ob = o;
  ob.bootstrap = 0;
  ob.phi_J_err.reset();
  std::mt19937 rng(o.bootstrap_seed);
  std::map<double, std::vector<size_t>> strata;  // NaN keys never compare equal: map them to one
  for (size_t i = 0; i < pts.size(); ++i) {
    const double key = m.stratum(pts[i]);
    strata[std::isnan(key) ? -1.0 : key].push_back(i);
  }
  const bool by_seed =
      std::any_of(pts.begin(), pts.end(), [](const Point& p) { return !p.seeds.empty(); });
  const long long single =
      std::count_if(pts.begin(), pts.end(), [](const Point& p) { return p.seeds.size() < 2; });
  std::vector<std::vector<double>> samples(r.params.size());
  int good = 0;
  for (int b = 0; b < o.bootstrap; ++b) {
    const std::vector<Point> re = resample(pts, by_seed, strata, rng);
    FitResult rb = m.fit(re, ob);
    if (!rb.converged || rb.params.size() != r.params.size()) continue;
    ++good;
    for (size_t k = 0; k < rb.params.size(); ++k) samples[k].push_back(rb.params[k].second.value);
  }
  r.message += "; bootstrap: " + std::to_string(good) + " of " + std::to_string(o.bootstrap) +
               " resamples converged";
  if (by_seed) {
    r.message += " (seeds resampled within each point";
    if (single) r.message += "; " + std::to_string(single) + " points with one seed stay fixed";
    r.message += ")";
  } else {
    r.message += " (points resampled: no seeds given)";
  }
  if (good < 2) {
    r.message += ", too few for bootstrap errors";
    return;
  }
  for (size_t k = 0; k < r.params.size(); ++k) {
    const auto& s = samples[k];
    double mean = 0, var = 0;
    for (double v : s) mean += v;
    mean /= double(s.size());
    for (double v : s) var += (v - mean) * (v - mean);
    r.params[k].second.bootstrap_stderr = std::sqrt(var / double(s.size() - 1));
  }
  r.errors = "bootstrap";
}

}  // namespace

Result<FitResult> fit(const std::vector<Point>& points, const FitOptions& options) {
  const ModelInfo* model = find_model(options.model);
  if (!model) {
    return Error{"model", "must be " + model_names_text() + " (got '" + options.model + "')"};
  }
  if (auto e = validate_options(options, *model)) return *e;
  std::vector<Point> window;
  for (size_t i = 0; i < points.size(); ++i) {
    if (auto e = check_point(points[i])) {
      return Error{"points[" + std::to_string(i) + "]." + e->field, e->message};
    }
    if (in_window(points[i], options)) window.push_back(points[i]);
  }
  FitResult r = model->fit(window, options);
  if (options.phi_range) r.window["phi_range"] = {options.phi_range->first, options.phi_range->second};
  if (options.gamma_dot_range)
    r.window["gamma_dot_range"] = {options.gamma_dot_range->first, options.gamma_dot_range->second};
  if (options.stability && r.converged) {
    detail::add_stability(window, options, *model, r);
    if (model->profile) r.profile = model->profile(window, r, options);
  } else if (options.stability) {
    r.message += "; no stability scan: the fit did not converge";
  }
  if (options.bootstrap > 0 && !r.params.empty() && !window.empty())
    bootstrap(window, options, *model, r);
  return r;
}

}  // namespace sj::fit
