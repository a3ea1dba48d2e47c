// FitResult and Point to/from JSON (the result JSON of spec/interfaces.md "Fitting from a file").
#pragma once
#include <nlohmann/json.hpp>

#include "common/fit/fit.hpp"

namespace sj::spec {
nlohmann::json to_json(const fit::FitResult& r);
nlohmann::json to_json(const fit::Point& p);
}  // namespace sj::spec
