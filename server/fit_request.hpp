// A POST /api/fits body, validated into a typed request (errors name the field), and which of a
// campaign's points it selects: the model's points, of one protocol, inside its window.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/util/result.hpp"
#include "server/points.hpp"

namespace sj::server {

struct FitRequest {
  nlohmann::json raw;  // as given (stored with the fit)
  std::string model;
  char scaling_case = 0;  // 'A' | 'B' for scaling, 0 otherwise
  std::string campaign;
  std::optional<std::pair<double, double>> phi_range, gamma_dot_range;
  std::optional<double> phi_J;
  std::optional<std::string> protocol;  // protocol id; none: the one with most points
  int bootstrap = 0;
  bool corrections = false;     // corrections to scaling (scaling model)
  std::optional<double> omega;  // fixes their exponent (fit library checks the range)

  std::string kind() const;  // "jammed_fraction", "scaling/A", ...
};

Result<FitRequest> parse_fit_request(const nlohmann::json& body);

// Which aggregated points a model is fitted to: the registry's filter (common/fit/registry.hpp).
bool model_accepts(const std::string& model, const PointRow& p);

struct PointSelection {
  std::vector<PointRow> rows;  // the model's points of `protocol` inside the request's window
  std::string protocol;        // "" when the model has no points
  nlohmann::json protocol_fields;
  std::vector<int64_t> jobs;                 // behind `rows`, ascending
  std::string fingerprint;                   // of `jobs` (a done job's summary never changes)
  std::vector<std::string> other_protocols;  // the model's points also exist in these
};

// `protocol`: the one to use (a stored fit's); none: the request's, or the one with most points
// (ties: more jobs, then the smaller id). Error naming "protocol" when the named one has no points.
Result<PointSelection> select_points(const std::vector<PointRow>& all, const FitRequest& req,
                                     const std::optional<std::string>& protocol);

}  // namespace sj::server
