// The one table of fit models. The CLI, the server (which points a model takes) and the dashboard
// (GET of the model list, see common/spec/fit_json models_json) all read it; adding a model is its
// own .cpp with a ModelInfo factory plus one line in registry.cpp.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/fit/fit.hpp"
#include "common/util/result.hpp"

namespace sj::fit {

// Which finished jobs' points a model is fitted to.
enum class MuFilter { kZero, kPositive, kAny };

struct PointFilter {
  std::string method;  // "qs" or "sllod"
  MuFilter mu = MuFilter::kAny;
  bool accepts(std::string_view job_method, double job_mu) const;
};

const char* mu_filter_name(MuFilter m);  // "zero" | "positive" | "any"

// One model fit of the points already inside the request's window (validated): picks the points
// it can use, finds its own starts, never runs the bootstrap or the stability scan itself.
using FitFn = FitResult (*)(const std::vector<Point>& window, const FitOptions& options);
// Model-specific option checks (case A needs phi_J, ...): an Error naming the FitOptions field.
using CheckFn = std::optional<Error> (*)(const FitOptions& options);
// The design variable a point bootstrap keeps fixed (each N keeps its number of points, ...).
using StratumFn = double (*)(const Point& p);

// One narrowed data set of the stability scan: its label ("phi: 50% of the half-width"), what it
// keeps (e.g. "phi": [lo, hi]) and its points.
struct ScanWindow {
  std::string label;
  std::vector<std::pair<std::string, std::vector<double>>> window;
  std::vector<Point> points;
  // Whether the instability rule looks at it: a window too thin to pin the model (fewer than 5
  // distinct phi, too few rates) is shown but not judged, since its fit may sit anywhere.
  bool judged = true;
  std::string why_not_judged;
};
// The narrowed windows of a model's stability scan, given the full fit (whose phi_J centres the
// phi windows) and the points inside the request's window.
using ScanFn = std::vector<ScanWindow> (*)(const std::vector<Point>& window, const FitResult& full,
                                           const FitOptions& options);
// A model's chi2 profile of a parameter (scaling case B: chi2(phi_J) from case-A refits); nullopt
// when the model or case has none.
using ProfileFn = std::optional<Profile> (*)(const std::vector<Point>& window,
                                             const FitResult& full, const FitOptions& options);

struct ModelInfo {
  std::string name;
  std::string summary;                      // one line for --help and the dashboard
  std::vector<std::string> param_names;     // interfaces.md order; "@MU" marks one per mu
  std::vector<std::string> watched_params;  // the stability rule's parameters of interest
  std::vector<std::string> cases;           // {"A", "B"} for scaling; empty: no case
  bool corrections = false;                 // accepts FitOptions::corrections
  PointFilter filter;
  CheckFn check_options;
  FitFn fit;
  StratumFn stratum;
  ScanFn scan;
  ProfileFn profile;
};

const std::vector<ModelInfo>& models();
const ModelInfo* find_model(std::string_view name);
// "jammed_fraction, scaling or frictional", for messages.
std::string model_names_text();

}  // namespace sj::fit
