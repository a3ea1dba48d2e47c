// The one JSON form of a job's RunSummary: printed by `shearjam-worker run` and sent by workers
// to the server on completion (docs/service.md "Result summary").
#pragma once
#include <nlohmann/json.hpp>

#include "common/dem/run.hpp"

namespace sj::spec {

// Keys in this order: S, S_err, P, P_err, S_kin, P_kin, z, steps, wall_seconds, errors_reliable,
// samples (decorrelated QS states for QS, measured blocks for SL), jammed_samples, and
// jammed_fraction for QS jobs only.
nlohmann::ordered_json run_summary_json(const dem::RunSummary& s);

}  // namespace sj::spec
