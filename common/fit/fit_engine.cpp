// Multi-start Levenberg-Marquardt, covariance and diagnosis shared by all three models.
#include "common/fit/fit_engine.hpp"

#include <algorithm>
#include <cmath>

#include "common/fit/chi2_tail.hpp"

namespace sj::fit::detail {

double to_value(const ParamDef& d, double x) {
  switch (d.transform) {
    case Transform::kExp: return std::exp(x);
    case Transform::kOffsetMinusExp: return d.offset - std::exp(x);
    default: return x;
  }
}

double to_internal(const ParamDef& d, double value) {
  switch (d.transform) {
    case Transform::kExp: return std::log(value);
    case Transform::kOffsetMinusExp: return std::log(d.offset - value);
    default: return value;
  }
}

double value_slope(const ParamDef& d, double x) {
  switch (d.transform) {
    case Transform::kExp: return std::exp(x);
    case Transform::kOffsetMinusExp: return -std::exp(x);
    default: return 1.0;
  }
}

namespace {

ceres::Solver::Options solver_options() {
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::DENSE_QR;  // problems are a few hundred residuals at most
  o.max_num_iterations = 500;
  o.function_tolerance = 1e-12;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-12;
  o.num_threads = 1;  // bitwise-reproducible output (the CLI promises deterministic JSON)
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

// Builds the problem on fresh storage holding `start`, with bounds and fixed parameters applied.
Solution build(const std::vector<ParamDef>& defs, const std::vector<double>& start, const Builder& b) {
  Solution s;
  s.problem = std::make_unique<ceres::Problem>();
  s.x = std::make_unique<double[]>(defs.size());
  for (size_t i = 0; i < defs.size(); ++i) {
    s.x[i] = std::clamp(start[i], defs[i].lower, defs[i].upper);
  }
  s.n_residuals = b(*s.problem, s.x.get());
  for (size_t i = 0; i < defs.size(); ++i) {
    double* p = &s.x[i];
    if (!s.problem->HasParameterBlock(p)) continue;
    if (defs[i].fixed) {
      s.problem->SetParameterBlockConstant(p);
      continue;
    }
    if (std::isfinite(defs[i].lower)) s.problem->SetParameterLowerBound(p, 0, defs[i].lower);
    if (std::isfinite(defs[i].upper)) s.problem->SetParameterUpperBound(p, 0, defs[i].upper);
  }
  return s;
}

std::vector<double*> free_blocks(const std::vector<ParamDef>& defs, Solution& s,
                                 std::vector<int>* index) {
  std::vector<double*> out;
  for (size_t i = 0; i < defs.size(); ++i) {
    if (defs[i].fixed || !s.problem->HasParameterBlock(&s.x[i])) continue;
    out.push_back(&s.x[i]);
    if (index) index->push_back(int(i));
  }
  return out;
}

std::string join_names(const std::vector<ParamDef>& defs, const std::vector<int>& which) {
  std::string out;
  for (size_t k = 0; k < which.size(); ++k) {
    out += (k ? ", " : "") + defs[which[k]].name;
  }
  return out;
}

// Dense Jacobian of the free internal variables at the solution.
Eigen::MatrixXd jacobian(Solution& s, const std::vector<double*>& blocks) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  ceres::CRSMatrix crs;
  double cost = 0;
  s.problem->Evaluate(eo, &cost, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  }
  return J;
}

// Covariance of the internal variables from the column-scaled Jacobian, or a note naming the
// parameters along the (near) null direction. Column scaling makes the rank test independent of
// the parameters' units (phi_J ~ 1e-5 precision next to log B_s ~ 1).
bool scaled_svd_covariance(const std::vector<ParamDef>& defs, const std::vector<int>& index,
                           const Eigen::MatrixXd& J, Eigen::MatrixXd& cov, std::string& note) {
  const int n = int(J.cols());
  Eigen::VectorXd scale(n);
  std::vector<int> dead;
  for (int c = 0; c < n; ++c) {
    scale(c) = J.col(c).norm();
    if (!(scale(c) > 0) || !std::isfinite(scale(c))) dead.push_back(index[c]);
  }
  if (!dead.empty()) {
    note = "cannot determine " + join_names(defs, dead) + ": the data do not depend on it";
    return false;
  }
  Eigen::MatrixXd Js = J * scale.cwiseInverse().asDiagonal();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Js, Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  if (J.rows() < n || sv(n - 1) < 1e-8 * sv(0)) {
    Eigen::VectorXd v = svd.matrixV().col(n - 1);
    std::vector<int> involved;
    for (int c = 0; c < n; ++c) {
      if (std::fabs(v(c)) > 0.25) involved.push_back(index[c]);
    }
    note = "cannot determine " + join_names(defs, involved) +
           ": the data constrain only a combination of them (rank-deficient Jacobian)";
    return false;
  }
  Eigen::MatrixXd inv_s2 = sv.cwiseInverse().cwiseAbs2().asDiagonal();
  Eigen::MatrixXd cs = svd.matrixV() * inv_s2 * svd.matrixV().transpose();
  cov = scale.cwiseInverse().asDiagonal() * cs * scale.cwiseInverse().asDiagonal();
  return true;
}

}  // namespace

Solution solve_best(const std::vector<ParamDef>& defs, const std::vector<std::vector<double>>& starts,
                    const Builder& b) {
  const ceres::Solver::Options opts = solver_options();
  Solution best;
  for (const auto& start : starts) {
    Solution s = build(defs, start, b);
    ceres::Solve(opts, s.problem.get(), &s.summary);
    const bool usable = s.summary.IsSolutionUsable() && std::isfinite(s.summary.final_cost);
    if (!best.problem) {
      best = std::move(s);
      continue;
    }
    const bool best_usable = best.summary.IsSolutionUsable() && std::isfinite(best.summary.final_cost);
    if (usable && (!best_usable || s.summary.final_cost < best.summary.final_cost)) best = std::move(s);
  }
  return best;
}

Estimate estimate(const std::vector<ParamDef>& defs, Solution& s) {
  Estimate e;
  const size_t n = defs.size();
  e.value.resize(n);
  for (size_t i = 0; i < n; ++i) e.value[i] = to_value(defs[i], s.x[i]);
  e.cov = Eigen::MatrixXd::Zero(n, n);
  e.chi2 = 2 * s.summary.final_cost;
  e.solver_report = s.summary.BriefReport();

  std::vector<int> index;
  std::vector<double*> blocks = free_blocks(defs, s, &index);
  e.dof = s.n_residuals - int(blocks.size());
  bool ok = s.summary.IsSolutionUsable() && std::isfinite(s.summary.final_cost);
  if (!ok) e.notes.push_back("the solver found no usable solution");
  if (s.summary.termination_type == ceres::NO_CONVERGENCE) {
    e.notes.push_back("the solver stopped at its iteration limit before converging");
    ok = false;
  }
  for (int i : index) {
    const ParamDef& d = defs[i];
    const double x = s.x[i];
    const bool at_lo = std::isfinite(d.lower) && x - d.lower <= 1e-6 * (1 + std::fabs(d.lower));
    const bool at_hi = std::isfinite(d.upper) && d.upper - x <= 1e-6 * (1 + std::fabs(d.upper));
    if (at_lo || at_hi) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.6g", e.value[i]);
      e.notes.push_back("cannot determine " + d.name + ": it ran to the limit of its range (" + buf +
                        ")");
      ok = false;
    }
  }

  if (!blocks.empty() && ok) {
    const int m = int(blocks.size());
    Eigen::MatrixXd cint(m, m);
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.num_threads = 1;
    ceres::Covariance cov(co);
    std::vector<const double*> cblocks(blocks.begin(), blocks.end());
    bool have = cov.Compute(cblocks, s.problem.get());
    if (have) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm(m, m);
      have = cov.GetCovarianceMatrix(cblocks, rm.data()) && rm.allFinite();
      cint = rm;
    }
    if (!have) {
      std::string note;
      have = scaled_svd_covariance(defs, index, jacobian(s, blocks), cint, note);
      if (!have) e.notes.push_back(note);
    }
    if (have) {
      for (int a = 0; a < m; ++a) {
        for (int b = 0; b < m; ++b) {
          e.cov(index[a], index[b]) = value_slope(defs[index[a]], s.x[index[a]]) * cint(a, b) *
                                      value_slope(defs[index[b]], s.x[index[b]]);
        }
      }
      e.cov_ok = true;
      // A positive scale whose log is uncertain by more than kMaxLogErr is not determined, only
      // bounded (e.g. dx of a step that no point resolves): say so instead of quoting 1e6 %.
      constexpr double kMaxLogErr = 5;
      for (int a = 0; a < m; ++a) {
        if (defs[index[a]].transform == Transform::kExp && !(std::sqrt(cint(a, a)) < kMaxLogErr)) {
          e.notes.push_back("cannot determine " + defs[index[a]].name +
                            ": its error is many times its value");
          have = false;
        }
      }
    }
    ok = ok && have;
  }
  e.converged = ok;
  return e;
}

FitResult make_result(const std::string& model, const std::string& fit_case,
                      const std::vector<ParamDef>& defs, const Estimate& est,
                      const std::vector<Derived>& derived, int n_points) {
  FitResult r;
  r.model = model;
  r.fit_case = fit_case;
  r.n_points = n_points;
  r.chi2_dof = est.dof > 0 ? est.chi2 / est.dof : kNaN;
  r.chi2 = est.chi2;
  r.dof = est.dof;
  r.p_value = chi2_upper_tail(est.chi2, est.dof);
  r.converged = est.converged;
  const double scale = std::sqrt(r.chi2_dof);  // NaN without degrees of freedom

  const size_t n = defs.size();
  std::vector<std::string> names;
  std::vector<Eigen::VectorXd> grads;  // each reported quantity as a gradient over the values
  for (size_t i = 0; i < n; ++i) {
    ParamValue v;
    v.value = est.value[i];
    v.fixed = defs[i].fixed;
    v.stderr_ = est.cov_ok ? std::sqrt(std::max(0.0, est.cov(i, i))) : kNaN;
    if (v.fixed && !est.cov_ok) v.stderr_ = 0;
    v.stderr_scaled = v.stderr_ * scale;
    r.params.emplace_back(defs[i].name, v);
    names.push_back(defs[i].name);
    grads.push_back(Eigen::VectorXd::Unit(n, i));
  }
  for (const Derived& d : derived) {
    ParamValue v;
    v.value = d.value;
    v.derived = true;
    v.stderr_ = est.cov_ok ? std::sqrt(std::max(0.0, double(d.gradient.dot(est.cov * d.gradient))))
                           : kNaN;
    v.stderr_scaled = v.stderr_ * scale;
    r.params.emplace_back(d.name, v);
    names.push_back(d.name);
    grads.push_back(d.gradient);
  }
  if (est.cov_ok) {
    for (size_t a = 0; a < names.size(); ++a) {
      for (size_t b = 0; b < names.size(); ++b) {
        const double c = grads[a].dot(est.cov * grads[b]);
        if (r.params[a].second.stderr_ > 0 && r.params[b].second.stderr_ > 0) {
          r.covariance[names[a]][names[b]] = c;
        }
      }
    }
  }
  r.message = "Ceres: " + est.solver_report;
  for (const std::string& note : est.notes) r.message += "; " + note;
  if (est.converged && r.params.size() && std::isfinite(r.chi2_dof) && r.chi2_dof > 4) {
    r.message += "; chi2/dof well above 1: the model or the point errors do not describe the data";
  }
  return r;
}

FitResult cannot_determine(const std::string& model, const std::string& fit_case,
                           const std::string& why, int n_points) {
  FitResult r;
  r.model = model;
  r.fit_case = fit_case;
  r.n_points = n_points;
  r.chi2_dof = kNaN;
  r.chi2 = kNaN;
  r.dof = 0;
  r.p_value = kNaN;
  r.converged = false;
  r.message = why;
  return r;
}

void add_extent(FitResult& r, const std::string& key, const std::vector<double>& values) {
  if (values.empty()) return;
  auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  r.window[key] = {*lo, *hi};
}

}  // namespace sj::fit::detail

namespace sj::fit::detail {

void propagate_fixed_error(const std::vector<ParamDef>& defs, size_t fixed_index, double err,
                           const Solution& solution, const Builder& build, Estimate& est) {
  if (!(err > 0) || !est.cov_ok) return;
  std::vector<double> shifted[2];
  for (int side = 0; side < 2; ++side) {
    std::vector<double> start(solution.x.get(), solution.x.get() + defs.size());
    start[fixed_index] = to_internal(defs[fixed_index], est.value[fixed_index] + (side ? err : -err));
    Solution s = solve_best(defs, {start}, build);
    if (!s.summary.IsSolutionUsable()) {
      est.notes.push_back("could not propagate the error of " + defs[fixed_index].name +
                          ": a refit at value +/- error failed");
      return;
    }
    for (size_t i = 0; i < defs.size(); ++i) shifted[side].push_back(to_value(defs[i], s.x[i]));
  }
  Eigen::VectorXd g(defs.size());
  for (size_t i = 0; i < defs.size(); ++i) g(i) = (shifted[1][i] - shifted[0][i]) / 2;
  g(fixed_index) = err;
  est.cov += g * g.transpose();
}

}  // namespace sj::fit::detail
