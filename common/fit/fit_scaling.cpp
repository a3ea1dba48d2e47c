// Critical-scaling fit of S and P together (spec/model.md "Critical scaling"): shared phi_J and
// beta, case A with phi_J fixed, case B with phi_J free; start from a coarse scan of the exponents.
#include <algorithm>
#include <cmath>
#include <set>

#include "common/fit/fit_engine.hpp"
#include "common/fit/models.hpp"
#include "common/fit/residuals.hpp"

namespace sj::fit::detail {
namespace {

// One observation of S or P: log value, weight V / V_err.
struct Obs {
  double phi, log_gd, log_V, w;
};

// Parameter order of interfaces.md; the positive amplitudes are fitted as logs.
enum Idx { kPhiJ, kBeta, kYphi, kYphiP, kS0, kP0, kAs, kAp, kBs, kBp, kCount };

constexpr double kLogLimit = 60;

// Crude amplitudes for fixed (phi_J, beta, y): V0 from the points nearest x = 0, A and B from
// how far the rescaled value rises above / falls below V0 on each side.
void amplitudes(const std::vector<Obs>& obs, double phi_J, double beta, double y, double* log_V0,
                double* log_A, double* log_B) {
  std::vector<std::pair<double, double>> xs;  // (x, log of V / gdot^(beta y))
  for (const Obs& o : obs) {
    xs.push_back({(o.phi - phi_J) * std::exp(-beta * o.log_gd), o.log_V - beta * y * o.log_gd});
  }
  std::vector<std::pair<double, double>> by_abs = xs;
  std::sort(by_abs.begin(), by_abs.end(),
            [](const auto& a, const auto& b) { return std::fabs(a.first) < std::fabs(b.first); });
  std::vector<double> near;
  for (size_t k = 0; k < std::max<size_t>(1, by_abs.size() / 4); ++k) near.push_back(by_abs[k].second);
  *log_V0 = median(near);
  std::vector<double> as, bs;
  for (const auto& [x, ls] : xs) {
    if (x > 0) as.push_back(std::log(std::max(std::exp(ls - *log_V0) - 1, 1e-3)) - y * std::log(x));
    if (x < 0) {
      bs.push_back(std::log(std::max(std::exp(*log_V0 - ls) - 1, 1e-3)) -
                   (2 / beta - y) * std::log(-x));
    }
  }
  *log_A = std::clamp(as.empty() ? 0.0 : median(as), -kLogLimit, kLogLimit);
  *log_B = std::clamp(bs.empty() ? 0.0 : median(bs), -kLogLimit, kLogLimit);
}

double side_cost(const std::vector<Obs>& obs, double phi_J, double beta, double y, double lV0,
                 double lA, double lB) {
  double c = 0;
  for (const Obs& o : obs) {
    const ScalingResidual r(o.phi, o.log_gd, o.log_V, o.w);
    const double d = (r.log_model(phi_J, beta, y, lV0, lA, lB) - o.log_V) * o.w;
    c += d * d;
  }
  return std::isfinite(c) ? c : kInf;
}

// Best y on a grid and its amplitudes for one side (S or P); returns the cost.
double best_side(const std::vector<Obs>& obs, double phi_J, double beta, double out[4]) {
  double best = kInf;
  for (double y : {0.6, 0.8, 1.0, 1.2, 1.5, 2.0}) {
    double lV0, lA, lB;
    amplitudes(obs, phi_J, beta, y, &lV0, &lA, &lB);
    const double c = side_cost(obs, phi_J, beta, y, lV0, lA, lB);
    if (c < best) {
      best = c;
      out[0] = y, out[1] = lV0, out[2] = lA, out[3] = lB;
    }
  }
  return best;
}

// Coarse scan over (phi_J, beta) with y and amplitudes chosen per side; the few best grid points
// become the LM starts.
std::vector<std::vector<double>> starts(const std::vector<Obs>& S, const std::vector<Obs>& P,
                                        const std::vector<double>& phi_J_grid) {
  std::vector<std::pair<double, std::vector<double>>> ranked;
  for (double phi_J : phi_J_grid) {
    for (double beta : {0.25, 0.35, 0.45, 0.6, 0.8}) {
      double s[4], p[4];
      const double c = best_side(S, phi_J, beta, s) + best_side(P, phi_J, beta, p);
      std::vector<double> x(kCount);
      x[kPhiJ] = phi_J, x[kBeta] = beta, x[kYphi] = s[0], x[kYphiP] = p[0];
      x[kS0] = s[1], x[kAs] = s[2], x[kBs] = s[3];
      x[kP0] = p[1], x[kAp] = p[2], x[kBp] = p[3];
      ranked.push_back({c, x});
    }
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::vector<double>> out;
  for (size_t k = 0; k < std::min<size_t>(6, ranked.size()); ++k) out.push_back(ranked[k].second);
  return out;
}

std::string side_check(const std::vector<Obs>& S, const std::vector<Obs>& P, double phi_J) {
  int above = 0, below = 0;
  for (const auto* obs : {&S, &P}) {
    for (const Obs& o : *obs) {
      above += o.phi > phi_J;
      below += o.phi < phi_J;
    }
  }
  if (!above) return "cannot determine A_s, A_p: no points above phi_J = " + fmt(phi_J);
  if (!below) return "cannot determine B_s, B_p: no points below phi_J = " + fmt(phi_J);
  return "";
}

FitResult fit_scaling(const std::vector<Point>& points, const FitOptions& o) {
  const std::string model = "scaling";
  const std::string fit_case(1, o.scaling_case);
  std::vector<Obs> S, P;
  int skipped = 0, used = 0;
  std::set<double> rates, phis;
  double phi_lo = kInf, phi_hi = -kInf;
  std::vector<double> phi_used, gd_used;
  for (const Point& p : points) {
    const bool base = std::isfinite(p.phi) && std::isfinite(p.gamma_dot) && p.gamma_dot > 0;
    const bool has_S = base && std::isfinite(p.S) && p.S > 0 && std::isfinite(p.S_err) && p.S_err > 0;
    const bool has_P = base && std::isfinite(p.P) && p.P > 0 && std::isfinite(p.P_err) && p.P_err > 0;
    if (!has_S && !has_P) {
      ++skipped;
      continue;
    }
    const double lg = std::log(p.gamma_dot);
    if (has_S) S.push_back({p.phi, lg, std::log(p.S), p.S / p.S_err});
    if (has_P) P.push_back({p.phi, lg, std::log(p.P), p.P / p.P_err});
    ++used;
    rates.insert(p.gamma_dot);
    phis.insert(p.phi);
    phi_lo = std::min(phi_lo, p.phi), phi_hi = std::max(phi_hi, p.phi);
    phi_used.push_back(p.phi), gd_used.push_back(p.gamma_dot);
  }
  const bool fixed = o.scaling_case == 'A';
  const int n_free = fixed ? kCount - 1 : kCount;
  std::string why;
  if (S.size() < 4 || P.size() < 4 || int(S.size() + P.size()) <= n_free) {
    why = "cannot determine the scaling parameters: only " + std::to_string(S.size()) +
          " points with S > 0 and S_err > 0 and " + std::to_string(P.size()) +
          " with P > 0 and P_err > 0 at gamma_dot > 0 (need at least 4 each and more than " +
          std::to_string(n_free) + " values in all)";
  } else if (rates.size() < 2) {
    why = "cannot determine beta: every point has gamma_dot = " + fmt(*rates.begin()) +
          " (two or more shear rates are needed)";
  } else if (phis.size() < 3) {
    why = "cannot determine phi_J, y_phi, y_phi_p: fewer than 3 distinct phi";
  } else if (fixed) {
    why = side_check(S, P, *o.phi_J);
  }
  const std::string skip_note =
      skipped ? "; skipped " + std::to_string(skipped) + " points without gamma_dot > 0 and S or P with errors"
              : "";
  if (!why.empty()) return cannot_determine(model, fit_case, why + skip_note, used);

  const double span = phi_hi - phi_lo;
  std::vector<ParamDef> defs(kCount);
  const char* names[kCount] = {"phi_J", "beta", "y_phi", "y_phi_p", "S0", "P0", "A_s", "A_p", "B_s", "B_p"};
  for (int i = 0; i < kCount; ++i) defs[i].name = names[i];
  defs[kPhiJ].lower = std::max(1e-3, phi_lo - span), defs[kPhiJ].upper = std::min(1 - 1e-3, phi_hi + span);
  defs[kPhiJ].fixed = fixed;
  defs[kBeta].lower = 0.05, defs[kBeta].upper = 2.0;
  for (int i : {kYphi, kYphiP}) defs[i].lower = 0.05, defs[i].upper = 5.0;
  for (int i : {kS0, kP0, kAs, kAp, kBs, kBp}) {
    defs[i].transform = Transform::kExp;
    defs[i].lower = -kLogLimit, defs[i].upper = kLogLimit;
  }

  std::vector<double> grid;
  if (fixed) {
    grid = {*o.phi_J};
  } else {
    for (int k = 0; k <= 10; ++k) grid.push_back(phi_lo + span * (-0.1 + 1.2 * k / 10));
  }
  const Builder build = [&S, &P](ceres::Problem& pb, double* x) {
    using Cost = ceres::AutoDiffCostFunction<ScalingResidual, 1, 1, 1, 1, 1, 1, 1>;
    for (const Obs& s : S) {
      pb.AddResidualBlock(new Cost(new ScalingResidual(s.phi, s.log_gd, s.log_V, s.w)), nullptr,
                          &x[kPhiJ], &x[kBeta], &x[kYphi], &x[kS0], &x[kAs], &x[kBs]);
    }
    for (const Obs& p : P) {
      pb.AddResidualBlock(new Cost(new ScalingResidual(p.phi, p.log_gd, p.log_V, p.w)), nullptr,
                          &x[kPhiJ], &x[kBeta], &x[kYphiP], &x[kP0], &x[kAp], &x[kBp]);
    }
    return int(S.size() + P.size());
  };
  Solution sol = solve_best(defs, starts(S, P, grid), build);
  Estimate est = estimate(defs, sol);
  if (!fixed) {
    const std::string side = side_check(S, P, est.value[kPhiJ]);
    if (!side.empty()) {
      est.notes.push_back(side.find("above") != std::string::npos
                              ? "cannot determine phi_J: no points above phi_J"
                              : "cannot determine phi_J: no points below phi_J");
      est.converged = false;
    }
  } else if (o.phi_J_err) {
    propagate_fixed_error(defs, kPhiJ, *o.phi_J_err, sol, build, est);
  }

  const std::vector<double>& v = est.value;
  std::vector<Derived> derived(2);
  derived[0] = {"y_gamma", v[kBeta] * v[kYphi], Eigen::VectorXd::Zero(kCount)};
  derived[0].gradient(kBeta) = v[kYphi], derived[0].gradient(kYphi) = v[kBeta];
  derived[1] = {"y_gamma_p", v[kBeta] * v[kYphiP], Eigen::VectorXd::Zero(kCount)};
  derived[1].gradient(kBeta) = v[kYphiP], derived[1].gradient(kYphiP) = v[kBeta];
  FitResult r = make_result(model, fit_case, defs, est, derived, used);
  add_extent(r, "phi", phi_used);
  add_extent(r, "gamma_dot", gd_used);
  r.message += skip_note;
  return r;
}

std::optional<Error> check_options(const FitOptions& o) {
  if (o.scaling_case != 'A' && o.scaling_case != 'B') return Error{"case", "must be A or B"};
  if (o.scaling_case == 'A' && !o.phi_J)
    return Error{"phi_J", "case A fixes phi_J: give its value (--phi-j X, e.g. from a "
                          "jammed_fraction fit), or use case B to fit it"};
  if (o.scaling_case == 'B' && o.phi_J)
    return Error{"phi_J", "case B fits phi_J: do not fix it (use case A for a fixed phi_J)"};
  return std::nullopt;
}

double stratum(const Point& p) { return p.gamma_dot; }

}  // namespace

ModelInfo scaling_model() {
  ModelInfo m;
  m.name = "scaling";
  m.summary = "critical scaling of S and P of frictionless SLLOD points (case A: phi_J fixed, "
              "case B: phi_J fitted)";
  m.param_names = {"phi_J", "beta", "y_phi", "y_phi_p", "S0",      "P0",
                   "A_s",   "A_p",  "B_s",   "B_p",     "y_gamma", "y_gamma_p"};
  m.cases = {"A", "B"};
  m.filter = {"sllod", MuFilter::kZero};
  m.check_options = check_options;
  m.fit = fit_scaling;
  m.stratum = stratum;
  return m;
}

}  // namespace sj::fit::detail
