// Critical-scaling fit of S and P together (spec/model.md "Critical scaling"): shared phi_J and
// beta, case A with phi_J fixed, case B with phi_J free; start from a coarse scan of the exponents.
#include <ceres/dynamic_autodiff_cost_function.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "common/fit/fit_engine.hpp"
#include "common/fit/models.hpp"
#include "common/fit/residuals.hpp"
#include "common/fit/stability.hpp"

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

// The correction parameters after the plain ones (fit_engine's one double per block).
enum CorrIdx { kCs = kCount, kCp, kOmega, kCountCorr };
static_assert(int(kSbCount) == int(kCountCorr) && int(kSbBp) == int(kBp) &&
              int(kSbPhiJ) == int(kPhiJ));

// One state point's S and P as the joint residual sees them.
struct Row {
  ScalingJointResidual r;
  bool cov_known = false;
};

// Residuals of every row through ScalingJointResidual over the first n_blocks parameters.
Builder joint_builder(const std::vector<Row>& rows, int n_blocks) {
  return [&rows, n_blocks](ceres::Problem& pb, double* x) {
    using Cost = ceres::DynamicAutoDiffCostFunction<ScalingJointResidual, 4>;
    std::vector<double*> blocks;
    for (int i = 0; i < n_blocks; ++i) blocks.push_back(&x[i]);
    int n = 0;
    for (const Row& row : rows) {
      auto* cost = new Cost(new ScalingJointResidual(row.r));
      for (int i = 0; i < n_blocks; ++i) cost->AddParameterBlock(1);
      cost->SetNumResiduals(row.r.n_residuals());
      pb.AddResidualBlock(cost, nullptr, blocks);
      n += row.r.n_residuals();
    }
    return n;
  };
}

FitResult fit_scaling(const std::vector<Point>& points, const FitOptions& o) {
  const std::string model = "scaling";
  const std::string fit_case(1, o.scaling_case);
  std::vector<Obs> S, P;
  std::vector<Row> rows;
  int skipped = 0, used = 0, cov_used = 0, cov_missing = 0, rho_clamped = 0;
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
    Row row;
    row.r.phi = p.phi, row.r.log_gd = lg;
    row.r.has_S = has_S, row.r.has_P = has_P;
    if (has_S) row.r.log_S = std::log(p.S), row.r.sd_S = p.S_err / p.S;
    if (has_P) row.r.log_P = std::log(p.P), row.r.sd_P = p.P_err / p.P;
    if (has_S && has_P) {
      if (std::isfinite(p.S_P_cov)) {
        // Delta method: cov(log S, log P) = cov(S, P) / (S P); as a correlation of the logs.
        double rho = p.S_P_cov / (p.S_err * p.P_err);
        constexpr double kMaxRho = 0.99;  // |rho| -> 1 makes the whitening singular
        if (std::fabs(rho) > kMaxRho) rho = std::copysign(kMaxRho, rho), ++rho_clamped;
        row.r.rho = rho;
        row.cov_known = true;
        ++cov_used;
      } else {
        ++cov_missing;
      }
    }
    rows.push_back(row);
    ++used;
    rates.insert(p.gamma_dot);
    phis.insert(p.phi);
    phi_lo = std::min(phi_lo, p.phi), phi_hi = std::max(phi_hi, p.phi);
    phi_used.push_back(p.phi), gd_used.push_back(p.gamma_dot);
  }
  const bool fixed = o.scaling_case == 'A';
  const bool corr = o.corrections;
  const bool omega_fixed = corr && o.correction_omega.has_value();
  const int n_free = (fixed ? kCount - 1 : kCount) + (corr ? (omega_fixed ? 2 : 3) : 0);
  std::string why;
  if (S.size() < 4 || P.size() < 4 || int(S.size() + P.size()) <= n_free) {
    why = "cannot determine the scaling parameters: only " + std::to_string(S.size()) +
          " points with S > 0 and S_err > 0 and " + std::to_string(P.size()) +
          " with P > 0 and P_err > 0 at gamma_dot > 0 (need at least 4 each and more than " +
          std::to_string(n_free) + " values in all)";
  } else if (rates.size() < 2) {
    why = "cannot determine beta: every point has gamma_dot = " + fmt(*rates.begin()) +
          " (two or more shear rates are needed)";
  } else if (corr && rates.size() < 3) {
    why = "cannot determine c_S, c_P, omega: corrections to scaling need three or more shear rates";
  } else if (phis.size() < 3) {
    why = "cannot determine phi_J, y_phi, y_phi_p: fewer than 3 distinct phi";
  } else if (fixed) {
    why = side_check(S, P, *o.phi_J);
  }
  const std::string skip_note =
      skipped ? "; skipped " + std::to_string(skipped) + " points without gamma_dot > 0 and S or P with errors"
              : "";
  if (!why.empty()) {
    FitResult r = cannot_determine(model, fit_case, why + skip_note, used);
    r.sp_correlation = cov_used ? "block_covariance" : "none";
    r.corrections = corr;
    return r;
  }
  const double log_gd_ref = std::log(*rates.rbegin());
  for (Row& row : rows) row.r.log_t = row.r.log_gd - log_gd_ref, row.r.corrections = corr;

  const double span = phi_hi - phi_lo;
  std::vector<ParamDef> defs(corr ? int(kCountCorr) : int(kCount));
  const char* names[kCountCorr] = {"phi_J", "beta", "y_phi", "y_phi_p", "S0",  "P0",   "A_s",
                                   "A_p",   "B_s",  "B_p",   "c_S",     "c_P", "omega"};
  for (size_t i = 0; i < defs.size(); ++i) defs[i].name = names[i];
  defs[kPhiJ].lower = std::max(1e-3, phi_lo - span), defs[kPhiJ].upper = std::min(1 - 1e-3, phi_hi + span);
  defs[kPhiJ].fixed = fixed;
  defs[kBeta].lower = 0.05, defs[kBeta].upper = 2.0;
  for (int i : {kYphi, kYphiP}) defs[i].lower = 0.05, defs[i].upper = 5.0;
  for (int i : {kS0, kP0, kAs, kAp, kBs, kBp}) {
    defs[i].transform = Transform::kExp;
    defs[i].lower = -kLogLimit, defs[i].upper = kLogLimit;
  }
  if (corr) {
    // c > -0.9 keeps 1 + c t^omega >= 0.1 for every t = gdot / gdot_ref <= 1.
    for (int i : {kCs, kCp}) defs[i].lower = -0.9, defs[i].upper = 20.0;
    defs[kOmega].lower = 0.05, defs[kOmega].upper = 4.0;
    defs[kOmega].fixed = omega_fixed;
  }

  std::vector<double> grid;
  if (fixed) {
    grid = {*o.phi_J};
  } else {
    for (int k = 0; k <= 10; ++k) grid.push_back(phi_lo + span * (-0.1 + 1.2 * k / 10));
  }
  // Without correlations or corrections the residuals are the independent S and P ones of
  // before, in the same order (same bits for the same input).
  const bool joint = corr || cov_used > 0;
  const Builder plain = [&S, &P](ceres::Problem& pb, double* x) {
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
  const Builder joint_build = joint_builder(rows, corr ? int(kCountCorr) : int(kCount));
  const std::vector<std::vector<double>> start_list = starts(S, P, grid);
  Solution sol;
  if (corr) {
    // The uncorrected optimum (with the same S-P correlations) as the base of the corrected
    // starts: small corrections of either sign, omega on a grid unless it is fixed.
    std::vector<Row> base_rows = rows;
    for (Row& row : base_rows) row.r.corrections = false;
    const std::vector<ParamDef> base_defs(defs.begin(), defs.begin() + kCount);
    const Solution base =
        solve_best(base_defs, start_list, cov_used ? joint_builder(base_rows, kCount) : plain);
    const std::vector<double> omegas =
        omega_fixed ? std::vector<double>{*o.correction_omega} : std::vector<double>{0.5, 1.0, 2.0};
    std::vector<std::vector<double>> corr_starts;
    for (double c0 : {0.1, -0.1}) {
      for (double om : omegas) {
        std::vector<double> x(base.x.get(), base.x.get() + kCount);
        x.insert(x.end(), {c0, c0, om});
        corr_starts.push_back(x);
      }
    }
    sol = solve_best(defs, corr_starts, joint_build);
  } else {
    sol = solve_best(defs, start_list, joint ? joint_build : plain);
  }
  const Builder& build = joint ? joint_build : plain;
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
  const int n_defs = int(defs.size());
  derived[0] = {"y_gamma", v[kBeta] * v[kYphi], Eigen::VectorXd::Zero(n_defs)};
  derived[0].gradient(kBeta) = v[kYphi], derived[0].gradient(kYphi) = v[kBeta];
  derived[1] = {"y_gamma_p", v[kBeta] * v[kYphiP], Eigen::VectorXd::Zero(n_defs)};
  derived[1].gradient(kBeta) = v[kYphiP], derived[1].gradient(kYphiP) = v[kBeta];
  FitResult r = make_result(model, fit_case, defs, est, derived, used);
  add_extent(r, "phi", phi_used);
  add_extent(r, "gamma_dot", gd_used);
  r.corrections = corr;
  r.sp_correlation = cov_used ? "block_covariance" : "none";
  if (cov_used) {
    r.message += "; S and P of " + std::to_string(cov_used) +
                 " points correlated by their S_P_cov (whitened residuals)";
    if (cov_missing) {
      r.message +=
          ", " + std::to_string(cov_missing) + " points without S_P_cov taken as uncorrelated";
    }
    if (rho_clamped) {
      r.message += ", " + std::to_string(rho_clamped) + " correlations beyond 0.99 clamped to 0.99";
    }
  } else if (cov_missing) {
    r.message += "; S_P_cov unknown: S and P of each point taken as uncorrelated";
  }
  if (corr) {
    r.message += "; corrections to scaling: S, P times (1 + c (gamma_dot / " +
                 fmt(*rates.rbegin()) + ")^omega)" + (omega_fixed ? " with omega fixed" : "");
  }
  r.message += skip_note;
  return r;
}

std::optional<Error> check_options(const FitOptions& o) {
  if (o.scaling_case != 'A' && o.scaling_case != 'B') return Error{"case", "must be A or B"};
  if (o.scaling_case == 'A' && !o.phi_J)
    return Error{"phi_J",
                 "case A fixes phi_J: give its value (--phi-j X, e.g. from a "
                 "jammed_fraction fit), or use case B to fit it"};
  if (o.scaling_case == 'B' && o.phi_J)
    return Error{"phi_J", "case B fits phi_J: do not fix it (use case A for a fixed phi_J)"};
  return std::nullopt;
}

double stratum(const Point& p) { return p.gamma_dot; }

// phi windows around phi_J, then the fastest rates left out: without the highest rate, and
// gamma_dot <= max / 10, max / 100, as long as a window keeps the rates the fit needs and
// differs from the one before.
std::vector<ScanWindow> scan(const std::vector<Point>& pts, const FitResult& full,
                             const FitOptions& o) {
  std::vector<ScanWindow> out = phi_windows(pts, param_value(full, "phi_J"));
  std::set<double> rates;
  for (const Point& p : pts) {
    if (std::isfinite(p.gamma_dot) && p.gamma_dot > 0) rates.insert(p.gamma_dot);
  }
  if (rates.empty()) return out;
  const size_t min_rates = o.corrections ? 3 : 2;
  const double top = *rates.rbegin();
  std::vector<std::pair<std::string, double>> cuts;
  if (rates.size() >= 2)
    cuts.push_back({"gamma_dot: without the highest rate " + fmt(top), *std::next(rates.rbegin())});
  cuts.push_back({"gamma_dot <= " + fmt(top / 10) + " (one decade below the highest)", top / 10});
  cuts.push_back(
      {"gamma_dot <= " + fmt(top / 100) + " (two decades below the highest)", top / 100});
  size_t last_kept = rates.size();
  for (const auto& [label, hi] : cuts) {
    const size_t kept =
        size_t(std::count_if(rates.begin(), rates.end(), [hi = hi](double g) { return g <= hi; }));
    if (kept < min_rates || kept == last_kept) continue;
    last_kept = kept;
    ScanWindow w;
    w.label = label;
    w.window = {{"gamma_dot", {*rates.begin(), hi}}};
    for (const Point& p : pts) {
      if (p.gamma_dot <= hi) w.points.push_back(p);
    }
    const size_t need = o.corrections ? kMinJudgedRatesCorrected : kMinJudgedRates;
    if (kept < need) {
      w.judged = false;
      w.why_not_judged = std::to_string(kept) + " rates";
    }
    out.push_back(std::move(w));
  }
  return out;
}

// chi2(phi_J) of case B: case-A refits at 17 phi_J across +/- 4 standard errors of case B's
// value. Its minimum is case B's chi2 at case B's phi_J; a rise of 1 marks +/- 1 sigma when the
// errors are right, and a flat or many-minimum profile shows what the data do not pin down.
std::optional<Profile> profile(const std::vector<Point>& pts, const FitResult& full,
                               const FitOptions& o) {
  if (o.scaling_case != 'B') return std::nullopt;
  double phi_J = kNaN, err = kNaN;
  for (const auto& [n, v] : full.params) {
    if (n == "phi_J") phi_J = v.value, err = v.stderr_;
  }
  if (!(err > 0) || !std::isfinite(phi_J)) return std::nullopt;
  FitOptions oa = o;
  oa.scaling_case = 'A';
  oa.phi_J_err.reset();
  oa.bootstrap = 0;
  Profile pr;
  constexpr int kHalf = 8;
  for (int k = -kHalf; k <= kHalf; ++k) {
    oa.phi_J = phi_J + 4.0 * err * k / kHalf;
    const FitResult r = fit_scaling(pts, oa);
    pr.phi_J.push_back(*oa.phi_J);
    pr.chi2.push_back(r.params.empty() || !std::isfinite(r.chi2) ? kNaN : r.chi2);
  }
  return pr;
}

}  // namespace

ModelInfo scaling_model() {
  ModelInfo m;
  m.name = "scaling";
  m.summary =
      "critical scaling of S and P of frictionless SLLOD points (case A: phi_J fixed, "
      "case B: phi_J fitted)";
  // c_S, c_P, omega only with corrections to scaling; y_gamma, y_gamma_p are derived.
  m.param_names = {"phi_J", "beta", "y_phi", "y_phi_p", "S0",    "P0",      "A_s",      "A_p",
                   "B_s",   "B_p",  "c_S",   "c_P",     "omega", "y_gamma", "y_gamma_p"};
  m.cases = {"A", "B"};
  m.filter = {"sllod", MuFilter::kZero};
  m.check_options = check_options;
  m.fit = fit_scaling;
  m.stratum = stratum;
  m.watched_params = {"phi_J", "beta", "y_phi", "y_phi_p"};
  m.corrections = true;
  m.scan = scan;
  m.profile = profile;
  return m;
}

}  // namespace sj::fit::detail
