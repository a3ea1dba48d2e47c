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
  std::string model = "jammed_fraction";   // a name of the registry (common/fit/registry.hpp)
  char scaling_case = 'A';                 // 'A': phi_J fixed, 'B': phi_J free (scaling only)
  std::optional<double> phi_J;             // fixed phi_J (case A, or --phi-j)
  std::optional<double> phi_J_err;         // its error, propagated into the report when known
  std::optional<std::pair<double, double>> phi_range;
  std::optional<std::pair<double, double>> gamma_dot_range;
  int bootstrap = 0;                       // > 0: also bootstrap errors over this many resamples
  unsigned bootstrap_seed = 1;
  // Corrections to scaling (scaling only): S and P each times (1 + c (gamma_dot / max rate)^omega),
  // c_S, c_P fitted; omega fitted unless correction_omega fixes it (docs/fitting.md).
  bool corrections = false;
  std::optional<double> correction_omega;
  // The stability scan (and case B's chi2 profile) after the fit; off only for the calibration
  // bench, which measures the fits themselves.
  bool stability = true;
};

struct ParamValue {
  double value = 0, stderr_ = 0;  // stderr_ NaN: not determined (JSON null, message says why)
  double stderr_scaled = 0;       // stderr_ * sqrt(chi2 / dof); NaN without degrees of freedom
  bool fixed = false;
  bool derived = false;  // a function of fitted parameters (y_gamma = beta * y_phi), not fitted itself
  std::optional<double> bootstrap_stderr;
};

// One refit of the stability scan on a narrowed window.
struct ScanEntry {
  std::string label;                                                // "phi: 50% of the half-width"
  std::vector<std::pair<std::string, std::vector<double>>> window;  // what it kept
  int n_points = 0;
  bool converged = false;
  std::vector<std::pair<std::string, ParamValue>> params;  // the watched parameters only
  bool judged = true;  // counted by the instability rule (see ScanWindow::judged)
};

struct Stability {
  std::vector<ScanEntry> scan;  // the full fit first, labelled "full window"
  bool unstable = false;
  std::vector<std::string> moved;  // watched parameters that moved beyond the rule
};

// chi2 of case-A refits on a grid of phi_J around case B's value (NaN where a refit failed).
struct Profile {
  std::vector<double> phi_J, chi2;
};

struct FitResult {
  std::string model;  // "jammed_fraction" | "scaling" | "frictional"
  std::string fit_case;  // "A" | "B" | "" (not scaling)
  std::vector<std::pair<std::string, ParamValue>> params;  // in the order of interfaces.md
  std::map<std::string, std::map<std::string, double>> covariance;
  double chi2_dof = 0;  // NaN when there are no degrees of freedom (JSON null)
  double chi2 = 0;      // NaN when nothing was fitted
  int dof = 0;          // residuals minus free parameters
  double p_value = 0;   // P(chi2' >= chi2) for dof degrees of freedom; NaN for dof <= 0
  std::string errors = "covariance";  // which error to quote: "covariance" | "bootstrap"
  std::string sp_correlation;         // scaling: "block_covariance" | "none"; else empty
  bool corrections = false;           // corrections to scaling were fitted
  int n_points = 0;
  std::map<std::string, std::vector<double>> window;  // e.g. "phi": [lo, hi]
  bool converged = false;
  std::string message;
  std::optional<Stability> stability;  // absent when the fit had nothing to scan
  std::optional<Profile> profile;      // scaling case B only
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
// model needs are skipped and counted in the message. An unknown model is an Error (field "model").
// Deterministic: same input, same bits.
Result<FitResult> fit(const std::vector<Point>& points, const FitOptions& options);

}  // namespace sj::fit
