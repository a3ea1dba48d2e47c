// What a job costs before it runs: the claim filter (max_particle_steps) and the worker's
// --time-limit compare this against what fits in the time a worker has left. JobSpec is only
// declared here, so the server's store can use the estimate without the engine's headers.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>

namespace sj::spec {

struct JobSpec;

// MD steps the relaxation of one QS strain step is assumed to take (docs/quasi_static.md "Cost":
// FIRE ~140-1400 near jamming, damped 13-140x that). Near-jamming values, so the estimate errs
// high: a worker that claims by it finishes in time rather than running out.
inline constexpr double kAssumedFireRelaxSteps = 1e3;
inline constexpr double kAssumedDampedRelaxSteps = 1e5;

// N times the MD steps the job will take: SL (strain_transient + strain_measure) / (gamma_dot dt),
// QS the same strain / qs.dgamma QS steps times the assumed relaxation length above, both as the
// engine plans them (the transient rounded up to whole output blocks). An upper bound for jobs
// with target_rel_error (they may stop early); the preparation is not counted.
double estimated_particle_steps(const JobSpec& spec);

// The same for a spec as JSON; nullopt when parse_job_spec rejects it.
std::optional<double> estimated_particle_steps_json(const nlohmann::json& spec);

}  // namespace sj::spec
