// Finite-size-scaling fit of the jammed fraction f(phi, L) (spec/model.md "Jamming point"):
// binomial maximum likelihood over phi_J, alpha, b, dx with a start built from each N's transition.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "common/fit/fit_engine.hpp"
#include "common/fit/models.hpp"
#include "common/fit/residuals.hpp"
#include "common/fit/stability.hpp"

namespace sj::fit::detail {
namespace {

struct JfPoint {
  double phi, log_L, f, n;
  long long N;
};

// Where and how wide one system size's transition is, from the rises of f between neighbouring
// phi: the centre is the rise-weighted mean phi, the width its spread. A tanh step of width w in
// phi has a spread of (pi / (2 sqrt 3)) w, hence the 1.1.
struct Transition {
  double L, centre, width;
};

std::vector<Transition> transitions(const std::vector<JfPoint>& data) {
  std::map<long long, std::vector<JfPoint>> by_N;
  for (const JfPoint& p : data) by_N[p.N].push_back(p);
  std::vector<Transition> out;
  for (auto& [N, pts] : by_N) {
    std::sort(pts.begin(), pts.end(), [](const JfPoint& a, const JfPoint& b) { return a.phi < b.phi; });
    double sw = 0, sm = 0;
    for (size_t k = 1; k < pts.size(); ++k) {
      const double rise = std::max(0.0, pts[k].f - pts[k - 1].f);
      sw += rise;
      sm += rise * (pts[k].phi + pts[k - 1].phi) / 2;
    }
    if (!(sw > 0)) continue;
    const double centre = sm / sw;
    double var = 0, min_gap = 1;
    for (size_t k = 1; k < pts.size(); ++k) {
      const double rise = std::max(0.0, pts[k].f - pts[k - 1].f);
      const double mid = (pts[k].phi + pts[k - 1].phi) / 2;
      var += rise * (mid - centre) * (mid - centre);
      if (pts[k].phi > pts[k - 1].phi) min_gap = std::min(min_gap, pts[k].phi - pts[k - 1].phi);
    }
    const double width = std::max(1.1 * std::sqrt(var / sw), min_gap / 2);
    out.push_back({std::exp(pts.front().log_L), centre, width});
  }
  return out;
}

// Starts for (phi_J, alpha, b, log dx): for each trial alpha, centre_L = phi_J - b L^-alpha is a
// straight line in L^-alpha, and dx = width_L L^alpha.
std::vector<std::vector<double>> starts(const std::vector<JfPoint>& data,
                                        const std::optional<double>& phi_J_fixed) {
  std::vector<Transition> tr = transitions(data);
  std::vector<std::vector<double>> out;
  if (tr.empty()) {
    std::vector<double> phis;
    for (const JfPoint& p : data) phis.push_back(p.phi);
    const double phi_J = phi_J_fixed.value_or(median(phis));
    out.push_back({phi_J, 1.0, 0.0, std::log(0.05)});
    return out;
  }
  for (double alpha : {1.0, 0.5, 1.5, 2.0, 3.0}) {
    double su = 0, suu = 0, sc = 0, suc = 0;
    std::vector<double> dxs;
    for (const Transition& t : tr) {
      const double u = std::pow(t.L, -alpha);
      su += u;
      suu += u * u;
      sc += t.centre;
      suc += u * t.centre;
      dxs.push_back(t.width * std::pow(t.L, alpha));
    }
    const double m = double(tr.size());
    double phi_J, b;
    if (phi_J_fixed) {
      phi_J = *phi_J_fixed;
      b = (phi_J * su - suc) / suu;  // least squares of phi_J - centre = b u
    } else if (tr.size() >= 2 && m * suu - su * su > 0) {
      const double slope = (m * suc - su * sc) / (m * suu - su * su);
      phi_J = (sc - slope * su) / m;
      b = -slope;
    } else {
      phi_J = sc / m;
      b = 0;
    }
    const double log_dx = std::log(median(dxs));
    out.push_back({phi_J, alpha, b, log_dx});
    out.push_back({phi_J_fixed.value_or(tr.back().centre), alpha, 0.0, log_dx});
  }
  return out;
}

FitResult fit_jammed_fraction(const std::vector<Point>& points, const FitOptions& o) {
  const std::string model = "jammed_fraction";
  std::vector<JfPoint> data;
  int skipped = 0, n_eff_known = 0;
  for (const Point& p : points) {
    // Correlated samples count as samples_effective independent ones; unknown: as samples.
    const bool has_eff = std::isfinite(p.samples_effective);
    const double n = has_eff ? p.samples_effective : double(p.samples);
    if (!std::isfinite(p.phi) || p.N <= 0 || p.samples <= 0 || !(n > 0) ||
        !std::isfinite(p.jammed_fraction)) {
      ++skipped;
      continue;
    }
    n_eff_known += has_eff;
    data.push_back({p.phi, std::log(box_side(p.phi, p.N)), p.jammed_fraction, n, p.N});
  }
  const int n = int(data.size());
  const int n_free = o.phi_J ? 3 : 4;
  std::set<long long> sizes;
  bool any_jammed = false, any_unjammed = false;
  for (const JfPoint& p : data) {
    sizes.insert(p.N);
    any_jammed = any_jammed || p.f > 0;
    any_unjammed = any_unjammed || p.f < 1;
  }
  std::string why;
  if (n <= n_free) {
    why = "cannot determine phi_J, alpha, b, dx: only " + std::to_string(n) +
          " usable points (need at least " + std::to_string(n_free + 1) +
          " with phi, N, jammed_fraction and samples > 0)";
  } else if (sizes.size() < 2) {
    why = "cannot determine alpha, b: every point has N = " + std::to_string(*sizes.begin()) +
          " (finite-size scaling needs two or more system sizes)";
  } else if (!any_jammed) {
    why = "cannot determine phi_J: no points above phi_J (no jammed sample at any phi)";
  } else if (!any_unjammed) {
    why = "cannot determine phi_J: no points below phi_J (every sample is jammed)";
  }
  if (!why.empty()) {
    if (skipped) why += "; skipped " + std::to_string(skipped) + " points without jammed_fraction/samples";
    return cannot_determine(model, "", why, n);
  }

  std::vector<ParamDef> defs = {
      {"phi_J", Transform::kIdentity, 0.0, 1.0},
      {"alpha", Transform::kIdentity, 0.05, 5.0},
      {"b", Transform::kIdentity},
      {"dx", Transform::kExp, std::log(1e-8), std::log(1e3)},
  };
  defs[0].fixed = o.phi_J.has_value();
  const Builder build = [&data](ceres::Problem& pb, double* x) {
    for (const JfPoint& p : data) {
      pb.AddResidualBlock(new ceres::AutoDiffCostFunction<JammedFractionResidual, 1, 1, 1, 1, 1>(
                              new JammedFractionResidual(p.phi, p.log_L, p.f, p.n)),
                          nullptr, &x[0], &x[1], &x[2], &x[3]);
    }
    return int(data.size());
  };
  Solution sol = solve_best(defs, starts(data, o.phi_J), build);
  Estimate est = estimate(defs, sol);
  const bool all_binary = std::all_of(data.begin(), data.end(),
                                      [](const JfPoint& p) { return p.f == 0 || p.f == 1; });
  if (all_binary && est.chi2 < 1e-6) {
    // Complete separation: the likelihood keeps rising as dx -> 0, so no finite dx is the answer.
    est.notes.push_back("cannot determine dx: every point is 0 or 1 and a step separates them "
                        "exactly (sample closer to phi_J or more configurations per point)");
    est.converged = false;
  }
  if (o.phi_J && o.phi_J_err) propagate_fixed_error(defs, 0, *o.phi_J_err, sol, build, est);
  FitResult r = make_result(model, "", defs, est, {}, n);

  std::vector<double> phis, Ns;
  for (const JfPoint& p : data) {
    phis.push_back(p.phi);
    Ns.push_back(double(p.N));
  }
  add_extent(r, "phi", phis);
  add_extent(r, "N", Ns);
  r.message += "; chi2 is the binomial deviance";
  if (n_eff_known == n) {
    r.message += " with samples_effective independent samples per point";
  } else if (n_eff_known > 0) {
    r.message += " with samples_effective where known (" + std::to_string(n - n_eff_known) +
                 " points count all samples as independent)";
  } else {
    r.message += " counting every sample as independent (no samples_effective)";
  }
  if (skipped) r.message += "; skipped " + std::to_string(skipped) + " points without jammed_fraction/samples";
  return r;
}

std::optional<Error> check_options(const FitOptions&) { return std::nullopt; }

double stratum(const Point& p) { return double(p.N); }

// phi windows around phi_J, and the data without the smallest N (the size most affected by
// corrections to finite-size scaling) while two or more sizes remain.
std::vector<ScanWindow> scan(const std::vector<Point>& pts, const FitResult& full,
                             const FitOptions&) {
  std::vector<ScanWindow> out = phi_windows(pts, param_value(full, "phi_J"));
  std::set<long long> sizes;
  for (const Point& p : pts) {
    if (p.N > 0) sizes.insert(p.N);
  }
  if (sizes.size() >= 3) {
    ScanWindow w;
    w.label = "N: without N = " + std::to_string(*sizes.begin());
    w.window = {{"N", {double(*std::next(sizes.begin())), double(*sizes.rbegin())}}};
    for (const Point& p : pts) {
      if (p.N != *sizes.begin()) w.points.push_back(p);
    }
    out.push_back(std::move(w));
  }
  return out;
}

}  // namespace

ModelInfo jammed_fraction_model() {
  ModelInfo m;
  m.name = "jammed_fraction";
  m.summary = "finite-size scaling of the QS jammed fraction f(phi, L): phi_J, alpha, b, dx";
  m.param_names = {"phi_J", "alpha", "b", "dx"};
  m.filter = {"qs", MuFilter::kZero};
  m.check_options = check_options;
  m.fit = fit_jammed_fraction;
  m.stratum = stratum;
  m.watched_params = {"phi_J", "alpha"};
  m.scan = scan;
  m.profile = nullptr;  // no profile for this model
  return m;
}

}  // namespace sj::fit::detail
