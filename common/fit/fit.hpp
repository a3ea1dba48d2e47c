// Public entry of the fitting library (spec/model.md "Jamming point", "Critical scaling",
// "Frictional scaling"; spec/interfaces.md "Fitting from a file"). Ceres + Eigen only.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/util/result.hpp"

namespace sj::fit {

// One aggregated state point (a row of POINTS.csv or of GET /api/points). Missing values are NaN
// (samples: 0).
struct Point {
  double phi = 0, gamma_dot = 0, mu = 0;
  long long N = 0;
  double S = 0, S_err = 0, P = 0, P_err = 0;
  double jammed_fraction = 0;
  long long samples = 0;
};

enum class Model { kJammedFraction, kScaling, kFrictional };

struct FitOptions {
  Model model = Model::kJammedFraction;
  char scaling_case = 'A';                 // 'A': phi_J fixed, 'B': phi_J free (scaling only)
  std::optional<double> phi_J;             // fixed phi_J (case A, or --phi-j)
  std::optional<double> phi_J_err;         // its error, propagated into the report when known
  std::optional<std::pair<double, double>> phi_range;
  std::optional<std::pair<double, double>> gamma_dot_range;
  int bootstrap = 0;                       // > 0: also bootstrap errors over this many resamples
  unsigned bootstrap_seed = 1;
};

struct ParamValue {
  double value = 0, stderr_ = 0;
  bool fixed = false;
  std::optional<double> bootstrap_stderr;
};

struct FitResult {
  std::string model;  // "jammed_fraction" | "scaling" | "frictional"
  std::string fit_case;  // "A" | "B" | "" (not scaling)
  std::vector<std::pair<std::string, ParamValue>> params;  // in the order of interfaces.md
  std::map<std::string, std::map<std::string, double>> covariance;
  double chi2_dof = 0;
  int n_points = 0;
  std::map<std::string, std::vector<double>> window;  // e.g. "phi": [lo, hi]
  bool converged = false;
  std::string message;
};

Result<std::vector<Point>> read_points_csv(const std::string& path);
Result<std::vector<Point>> parse_points_csv(const std::string& text);
std::optional<Model> parse_model(const std::string& name);

// Never throws for bad data: degenerate input gives converged = false with a message saying
// which parameter cannot be determined. Error only for unusable options.
Result<FitResult> fit(const std::vector<Point>& points, const FitOptions& options);

}  // namespace sj::fit
