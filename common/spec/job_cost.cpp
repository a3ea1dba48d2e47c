// The engine's own block plan gives the step count, so the estimate counts exactly the steps the
// run will take (the transient rounded up to whole blocks included).
#include "common/spec/job_cost.hpp"

#include "common/dem/run_support.hpp"
#include "common/spec/job_spec.hpp"

namespace sj::spec {

double estimated_particle_steps(const JobSpec& s) {
  const dem::BlockPlan plan = dem::plan_blocks(to_run_config(s));
  double steps = double(plan.total_blocks) * double(plan.steps_per_block);
  if (s.method == Method::kQuasiStatic) {
    steps *=
        s.qs.relax == Relaxation::kFire ? kAssumedFireRelaxSteps : kAssumedDampedRelaxSteps;
  }
  return double(s.N) * steps;
}

std::optional<double> estimated_particle_steps_json(const nlohmann::json& spec) {
  auto parsed = parse_job_spec(spec);
  if (!parsed) return std::nullopt;
  return estimated_particle_steps(parsed.value());
}

}  // namespace sj::spec
