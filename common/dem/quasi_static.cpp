// Quasi-static shear driver (spec/model.md "Quasi-static shear"). Written by the friction/QS work
// (issue 3); until then a QS job fails with a clear message rather than a wrong result.
#include "common/dem/run_support.hpp"

namespace sj::dem {

RunOutcome run_quasi_static(const RunConfig&, const RunHooks&, SystemState start, RunOutcome out,
                            int64_t, std::chrono::steady_clock::time_point) {
  out.status = RunOutcome::Status::kFailed;
  out.error = "method: quasi-static shear is not available in this engine build yet";
  out.final_state = std::move(start);
  return out;
}

}  // namespace sj::dem
