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
  // The mu cell as written in the CSV ("0.20"), so frictional parameter names keep the user's text
  // (phi_S@0.20). Empty: names use mu formatted with %g.
  std::string mu_text;
};

struct FitOptions {
  std::string model = "jammed_fraction";  // a name of the registry (common/fit/registry.hpp)
  char scaling_case = 'A';                 // 'A': phi_J fixed, 'B': phi_J free (scaling only)
  std::optional<double> phi_J;             // fixed phi_J (case A, or --phi-j)
  std::optional<double> phi_J_err;         // its error, propagated into the report when known
  std::optional<std::pair<double, double>> phi_range;
  std::optional<std::pair<double, double>> gamma_dot_range;
  int bootstrap = 0;                       // > 0: also bootstrap errors over this many resamples
  unsigned bootstrap_seed = 1;
};

struct ParamValue {
  double value = 0, stderr_ = 0;  // stderr_ NaN: not determined (JSON null, message says why)
  bool fixed = false;
  bool derived = false;  // a function of fitted parameters (y_gamma = beta * y_phi), not fitted itself
  std::optional<double> bootstrap_stderr;
};

struct FitResult {
  std::string model;  // "jammed_fraction" | "scaling" | "frictional"
  std::string fit_case;  // "A" | "B" | "" (not scaling)
  std::vector<std::pair<std::string, ParamValue>> params;  // in the order of interfaces.md
  std::map<std::string, std::map<std::string, double>> covariance;
  double chi2_dof = 0;  // NaN when there are no degrees of freedom (JSON null)
  int n_points = 0;
  std::map<std::string, std::vector<double>> window;  // e.g. "phi": [lo, hi]
  bool converged = false;
  std::string message;
};

Result<std::vector<Point>> read_points_csv(const std::string& path);
Result<std::vector<Point>> parse_points_csv(const std::string& text);

// Range check of one point's values (NaN = missing is fine): an Error whose field is the column
// name ("S_err"). fit() and the CSV reader both apply it.
std::optional<Error> check_point(const Point& p);

// Never throws for bad data: degenerate input gives converged = false with a message saying
// which parameter cannot be determined. Error for unusable options (field "phi_J", "phi_range",
// ...) and for out-of-range point values (field "points[3].S_err"); points missing a value the
// model needs are skipped and counted in the message. An unknown model is an Error (field "model"). Deterministic: same input, same bits.
Result<FitResult> fit(const std::vector<Point>& points, const FitOptions& options);

}  // namespace sj::fit
