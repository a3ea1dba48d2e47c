// Public entry of the fitting library (spec/model.md "Jamming point", "Critical scaling",
// "Frictional scaling"; spec/interfaces.md "Fitting from a file"). Ceres + Eigen only.
#pragma once
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/util/result.hpp"

namespace sj::fit {

// One seed (one job) of a state point: its own means and errors from its block series.
// Missing values are NaN (samples: 0).
struct SeedValue {
  double S = std::numeric_limits<double>::quiet_NaN();
  double S_err = std::numeric_limits<double>::quiet_NaN();
  double P = std::numeric_limits<double>::quiet_NaN();
  double P_err = std::numeric_limits<double>::quiet_NaN();
  double S_P_cov = std::numeric_limits<double>::quiet_NaN();  // covariance of the S and P means
  double jammed_fraction = std::numeric_limits<double>::quiet_NaN();
  long long samples = 0;  // measured samples of the jammed indicator
  // Independent samples those amount to (from their autocorrelation); NaN: unknown.
  double samples_effective = std::numeric_limits<double>::quiet_NaN();
};

// One aggregated state point (a row of POINTS.csv or of GET /api/points). Missing values are NaN
// (samples: 0).
struct Point {
  double phi = 0, gamma_dot = 0, mu = 0;
  long long N = 0;
  double S = 0, S_err = 0, P = 0, P_err = 0;
  double jammed_fraction = 0;
  long long samples = 0;
  // Independent samples of the jammed indicator, summed over seeds. NaN: unknown, and the
  // finite-size-scaling likelihood counts `samples` as independent (the behaviour before it).
  double samples_effective = std::numeric_limits<double>::quiet_NaN();
  // Covariance of this point's S and P means (one trajectory gives both). NaN: unknown, and the
  // scaling fit treats it as 0 and says so.
  double S_P_cov = std::numeric_limits<double>::quiet_NaN();
  // The seeds behind the point, when known (point_from_seeds): the bootstrap resamples them.
  std::vector<SeedValue> seeds;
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

// Mean of the seed means; error = max(sqrt(sum err_i^2) / n, seed scatter / sqrt(n)). The seed
// aggregation of GET /api/points and of the seed bootstrap (one rule for both).
struct SeedMean {
  double mean = 0, err = 0;
};
SeedMean combine_seed_means(const std::vector<double>& means, const std::vector<double>& errs);

// The point of `seeds` at base's (phi, gamma_dot, mu, N, mu_text); base's other values are
// replaced. S, P: combine_seed_means over the seeds that have them; S_P_cov: the seeds' mean
// correlation applied to the combined errors (NaN if any seed with S and P lacks it);
// jammed_fraction: pooled over samples; samples, samples_effective: sums (a seed without
// samples_effective counts its samples; NaN when no seed has it). `seeds` is kept in the point.
Point point_from_seeds(const Point& base, std::vector<SeedValue> seeds);

// POINTS.csv: optional columns samples_effective, S_P_cov and seed. With a seed column each row is
// one seed, and the rows sharing phi, gamma_dot, mu, N are one point (point_from_seeds).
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
