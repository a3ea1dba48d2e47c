// FitResult and Point to/from JSON (the result JSON of spec/interfaces.md "Fitting from a file").
#pragma once
#include <nlohmann/json.hpp>

#include "common/fit/fit.hpp"

namespace sj::spec {
nlohmann::json to_json(const fit::FitResult& r);
nlohmann::json to_json(const fit::Point& p);
// The registry's models for the dashboard: [{"name", "summary", "params": [...], "cases": [...],
// "filter": {"method": "qs"|"sllod", "mu": "zero"|"positive"|"any"}}, ...] in registry order.
nlohmann::json models_json();
}  // namespace sj::spec
