// run_simulation: preparation, then blocks of SLLOD steps or of quasi-static steps through the one
// block loop (block_loop.hpp), health checks and averages (spec/model.md "Shear by SLLOD";
// docs/engine.md). The quasi-static step and relaxation live in quasi_static.cpp.
#include "common/dem/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "common/dem/block_loop.hpp"
#include "common/dem/dynamics.hpp"
#include "common/dem/prepare.hpp"
#include "common/dem/quasi_static.hpp"
#include "common/dem/rattlers.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/thread_policy.hpp"

namespace sj::dem {
namespace {

using Clock = std::chrono::steady_clock;

// One SL block: MD steps, sampled every kSampleEvery steps and at the block's end; z_nr of the
// block's last sample (a full rattler analysis per sample would cost more than it tells).
BlockAdvance sllod_block(const BlockPlan& plan) {
  return [steps = plan.steps_per_block](Dynamics& d, BlockAccumulator& acc) -> Status {
    const double area = d.s.L * d.s.L;
    const int64_t n = int64_t(d.s.size());
    StepSample sample;
    // Sampling every kSampleEvery steps costs a fraction of sampling every step; samples that
    // close are strongly correlated anyway. Each group of steps ends at a sample (sllod_steps).
    for (int64_t k = 0; k < steps;) {
      const int64_t group = std::min(kSampleEvery - k % kSampleEvery, steps - k);
      if (!sllod_steps(d, group, &sample)) return Error{"", d.failure};
      k += group;
      acc.add(sample, area, n);
    }
    if (steps > 0) acc.add_z_nr(rattler_free_contacts(d).z_nr);
    return Ok{};
  };
}

}  // namespace

RunOutcome run_simulation(const RunConfig& c, const RunHooks& hooks) {
  const auto t0 = Clock::now();
  RunOutcome out;
  auto fail = [&](const Error& e) {
    out.status = RunOutcome::Status::kFailed;
    out.error = e.to_string();
    return out;
  };
  if (auto st = validate_run_config(c); !st.ok()) return fail(st.error());

  // The job's own start: the --init state as given (load_dynamics copies it once), or a
  // prepared packing.
  SystemState prepared_start;
  if (!c.init) {
    auto prepared =
        prepared_configuration(c.N, c.phi, c.seed, c.contact,
                               c.exact_threads ? c.threads : engine_threads(c.N, c.threads));
    if (!prepared.ok()) return fail(prepared.error());
    prepared_start = std::move(prepared.value().state);
    out.summary.preparation = prepared.value().report;
  }
  const SystemState& start = c.init ? *c.init : prepared_start;
  out.strain_origin = start.strain;
  int64_t steps = 0;
  if (c.resume) {
    out.series = c.resume->series;
    out.strain_origin = c.resume->strain_origin;
    out.summary.preparation = c.resume->preparation;
    steps = c.resume->steps;
  }
  const bool qs = c.method == Method::kQuasiStatic;
  const BlockPlan plan = plan_blocks(c);
  Dynamics d;
  // QS relaxation is plain damped dynamics: no SLLOD term (gamma_dot = 0).
  const int threads =
      c.exact_threads ? c.threads : engine_threads(int64_t(start.size()), c.threads);
  if (auto st =
          load_dynamics(d, start, c.contact, qs ? 0.0 : c.gamma_dot, c.dt, threads, kDefaultSkin);
      !st.ok())
    return fail(st.error());
  prepared_start = SystemState{};  // the working copy holds the state now: free its memory
  d.steps = steps;
  const BlockAdvance advance = qs ? quasi_static_block(c, plan) : sllod_block(plan);
  if (auto st = run_blocks(c, hooks, d, out, plan, t0, advance, /*just_loaded=*/true); !st.ok()) {
    out.final_state = export_state(d);
    return fail(st.error());
  }
  out.final_state = export_state(d);
  if (out.status != RunOutcome::Status::kCancelled) out.status = RunOutcome::Status::kDone;
  finish_summary(c, plan, d.steps, t0, out);
  out.summary.threads = threads;
  if (qs) finish_quasi_static_summary(c, plan, out);
  return out;
}

}  // namespace sj::dem
