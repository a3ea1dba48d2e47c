// The --init configuration of `shearjam-worker run`: read and validated by common/h5, then
// checked against the job spec (same N, same packing fraction) so a run never silently simulates
// a different system than its spec says.
#pragma once
#include <string>

#include "common/dem/state.hpp"
#include "common/spec/job_spec.hpp"
#include "common/util/result.hpp"

namespace sj::worker {

// phi = sum_i pi sigma_i^2 / 4 / L^2 (spec/model.md "System").
double packing_fraction(const dem::SystemState& s);

// Relative tolerance of the phi check: far above round-off of the sum, far below any phi step
// a campaign would use.
constexpr double kInitPhiRelTol = 1e-6;

Result<dem::SystemState> load_init_config(const std::string& path,
                                          const std::string& job_path,
                                          const spec::JobSpec& spec);

}  // namespace sj::worker
