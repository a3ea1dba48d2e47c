// Reading JOB.json for `shearjam-worker run`: file, JSON syntax and job-spec validation, each
// failure one line that names the file and the field ("job.json: field phi: must be in (0, 1)").
#pragma once
#include <string>

#include "common/spec/job_spec.hpp"
#include "common/util/result.hpp"

namespace sj::worker {

// With `for_init`, N may be any integer >= 2 (an --init file fixes the disks; the multiple-of-4
// rule exists only for the seeded four-species packing). Every other rule is parse_job_spec's.
Result<spec::JobSpec> read_job_file(const std::string& path, bool for_init);

}  // namespace sj::worker
