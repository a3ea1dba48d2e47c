// run_simulation: preparation, blocks of SLLOD steps, health checks, averages (spec/model.md
// "Shear by SLLOD"; docs/engine.md). The quasi-static driver lives in quasi_static.cpp.
#include "common/dem/run.hpp"

#include <chrono>
#include <cmath>
#include <string>

#include "common/dem/block_average.hpp"
#include "common/dem/dynamics.hpp"
#include "common/dem/packing.hpp"
#include "common/dem/prepare.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/stability.hpp"

namespace sj::dem {
namespace {

using Clock = std::chrono::steady_clock;

struct BlockSums {
  double S = 0, P = 0, S_kin = 0, P_kin = 0, ke = 0, z = 0;
  double max_overlap = 0, S_last = 0;
  int64_t max_i = -1, max_j = -1;
  int64_t samples = 0;
  void add(const StepSample& s, double area, int64_t n) {
    S_last = -s.contacts.sxy / area;
    S += S_last;
    P += 0.5 * (s.contacts.sxx + s.contacts.syy) / area;
    S_kin += -s.kinetic.pxpy / area;
    P_kin += 0.5 * s.kinetic.p2 / area;
    ke += 0.5 * s.kinetic.p2;
    z += 2.0 * double(s.contacts.contacts) / double(n);
    if (s.contacts.max_overlap_ratio > max_overlap) {
      max_overlap = s.contacts.max_overlap_ratio;
      max_i = s.contacts.max_overlap_i;
      max_j = s.contacts.max_overlap_j;
    }
    ++samples;
  }
};

Status run_sllod_blocks(const RunConfig& c, const RunHooks& hooks, Dynamics& d, RunOutcome& out,
                        const BlockPlan& plan, Clock::time_point t0) {
  const double area = d.s.L * d.s.L;
  const int64_t n = int64_t(d.s.size());
  int64_t steps_at_start = d.steps;
  for (int64_t b = int64_t(out.series.size()); b < plan.total_blocks; ++b) {
    if (auto st = begin_block(d); !st.ok()) return st;
    BlockSums sums;
    StepSample sample;
    for (int64_t k = 0; k < plan.steps_per_block; ++k) {
      // Sampling every kSampleEvery steps (and at each block's end) costs a fraction of sampling
      // every step; samples that close are strongly correlated anyway.
      const bool take = (k + 1) % kSampleEvery == 0 || k + 1 == plan.steps_per_block;
      if (!sllod_step(d, take ? &sample : nullptr)) return Error{"", d.failure};
      if (take) sums.add(sample, area, n);
    }
    if (auto st = check_health(d, sums.max_overlap, sums.max_i, sums.max_j, sums.ke / double(sums.samples));
        !st.ok())
      return st;
    const double inv = 1.0 / double(sums.samples);
    SeriesRow row{d.s.strain, d.s.time, sums.S * inv, sums.P * inv, sums.S_kin * inv,
                  sums.P_kin * inv, sums.ke * inv, sums.z * inv, sums.S_last};
    out.series.push_back(row);
    if (!report_block(c, hooks, d, out, plan, t0, steps_at_start)) {
      out.status = RunOutcome::Status::kCancelled;
      return Ok{};
    }
  }
  return Ok{};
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

  SystemState start;
  if (c.init) {
    start = *c.init;
  } else {
    auto prepared = prepared_configuration(c.N, c.phi, c.seed, c.contact, c.threads);
    if (!prepared.ok()) return fail(prepared.error());
    start = std::move(prepared.value());
  }
  out.strain_origin = start.strain;
  int64_t steps = 0;
  if (c.resume) {
    out.series = c.resume->series;
    out.strain_origin = c.resume->strain_origin;
    steps = c.resume->steps;
  }
  if (c.method == Method::kQuasiStatic) {
    return run_quasi_static(c, hooks, std::move(start), std::move(out), steps, t0);
  }

  const BlockPlan plan = plan_blocks(c);
  Dynamics d;
  if (auto st = load_dynamics(d, start, c.contact, c.gamma_dot, c.dt, c.threads, kDefaultSkin); !st.ok())
    return fail(st.error());
  d.steps = steps;
  if (auto st = run_sllod_blocks(c, hooks, d, out, plan, t0); !st.ok()) {
    out.final_state = export_state(d);
    return fail(st.error());
  }
  out.final_state = export_state(d);
  if (out.status != RunOutcome::Status::kCancelled) out.status = RunOutcome::Status::kDone;
  finish_summary(c, plan, d.steps, t0, out);
  return out;
}

}  // namespace sj::dem
