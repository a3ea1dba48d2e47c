// Provenance of a result (docs/service.md "Provenance"): the build (common/util/build_info.hpp),
// the host, thread count and worker that ran it, its start and end times and how often it was
// resumed from a checkpoint. One record feeds both the summary JSON and the HDF5 /provenance.
#pragma once
#include <nlohmann/json.hpp>

#include <string>

#include "common/h5/h5_layout.hpp"

namespace sj::worker {

// Now as ISO 8601 UTC with milliseconds, e.g. "2026-12-17T18:03:04.512Z".
std::string iso_utc_now();
std::string host_name();

// The build's fields filled in; the caller sets host/worker/threads/times/resumes.
h5::Provenance build_provenance();
nlohmann::ordered_json provenance_json(const h5::Provenance& p);

}  // namespace sj::worker
