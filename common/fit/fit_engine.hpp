// Model-independent machinery of the fits: parameter transforms and bounds, multi-start
// Levenberg-Marquardt, covariance with rank diagnosis, and assembly of a FitResult.
#pragma once
#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "common/fit/fit.hpp"

namespace sj::fit::detail {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// How the solver's internal variable maps to the reported value. Positivity and "below the lowest
// point" are reparameterisations rather than bounds, so LM never sits on a wall for them.
enum class Transform {
  kIdentity,        // value = x
  kExp,             // value = exp(x): strictly positive scales (dx, S0, A_s, B...)
  kOffsetMinusExp,  // value = offset - exp(x): phi_S strictly below the lowest point of its mu
};

struct ParamDef {
  std::string name;
  Transform transform = Transform::kIdentity;
  double lower = -kInf, upper = kInf;  // bounds on the internal variable
  double offset = 0;                   // kOffsetMinusExp only
  bool fixed = false;
};

double to_value(const ParamDef& d, double x);
double to_internal(const ParamDef& d, double value);
double value_slope(const ParamDef& d, double x);  // d value / d x

// Adds the residual blocks for parameter storage x (one double per ParamDef, same order) and
// returns the number of residuals added.
using Builder = std::function<int(ceres::Problem& problem, double* x)>;

struct Solution {
  std::unique_ptr<ceres::Problem> problem;
  std::unique_ptr<double[]> x;
  ceres::Solver::Summary summary;
  int n_residuals = 0;
};

// Solves from every start (internal values, clamped into the bounds) and keeps the lowest final
// cost among usable solutions; the first start wins ties so the choice is deterministic.
Solution solve_best(const std::vector<ParamDef>& defs, const std::vector<std::vector<double>>& starts,
                    const Builder& build);

struct Estimate {
  std::vector<double> value;  // reported values, per ParamDef
  Eigen::MatrixXd cov;        // covariance of the reported values (fixed rows/columns 0)
  bool cov_ok = false;
  double chi2 = 0;
  int dof = 0;
  bool converged = false;
  std::vector<std::string> notes;  // diagnoses, joined into the message
  std::string solver_report;
};

// Values, covariance (ceres::Covariance, dense SVD) and diagnosis: a parameter on its bound or a
// rank-deficient Jacobian makes converged false and names the parameters involved.
Estimate estimate(const std::vector<ParamDef>& defs, Solution& solution);

// A function of the reported values; gradient is d derived / d value per ParamDef.
struct Derived {
  std::string name;
  double value = 0;
  Eigen::VectorXd gradient;
};

FitResult make_result(const std::string& model, const std::string& fit_case,
                      const std::vector<ParamDef>& defs, const Estimate& est,
                      const std::vector<Derived>& derived, int n_points);

// The "cannot determine" result: no parameters, converged false, the reason as the message.
FitResult cannot_determine(const std::string& model, const std::string& fit_case,
                           const std::string& why, int n_points);

// Window extents of the points used: "phi": [min, max] and the like.
void add_extent(FitResult& r, const std::string& key, const std::vector<double>& values);

}  // namespace sj::fit::detail

namespace sj::fit::detail {

// Adds the error of a fixed parameter (case A's phi_J +/- phi_J_err) to the covariance: refits at
// value +/- err from the solution and adds the outer product of the central-difference shift of
// every value (a linear propagation that needs no derivative of the optimum).
void propagate_fixed_error(const std::vector<ParamDef>& defs, size_t fixed_index, double err,
                           const Solution& solution, const Builder& build, Estimate& est);

}  // namespace sj::fit::detail
