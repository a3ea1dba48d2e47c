// Quasi-static shear driver (spec/model.md "Quasi-static shear", docs/quasi_static.md): affine
// steps, each followed by a relaxation until the kinetic energy per disk is below e_th.
#include <algorithm>
#include <cmath>
#include <string>

#include "common/dem/block_average.hpp"
#include "common/dem/prepare.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/stability.hpp"

namespace sj::dem {
namespace {

using Clock = std::chrono::steady_clock;

// Relaxes after an affine step. The criterion "KE per disk < e_th" is tested only once the kinetic
// energy has decreased at least once since the step (or since a FIRE reset): right after the step
// the system starts from rest, and its first steps have a small KE although it is far from
// balance. Returns the number of MD steps, or an error when the cap is reached.
Result<int64_t> relax(Dynamics& d, const QuasiStaticParams& q, double dt_job, double dt_max) {
  const double n = double(d.s.size());
  // FIRE with the paper's constants (prepare.hpp); dt grows at most to the stability limit and
  // the dashpots stay on.
  FireOptions fire_options;
  fire_options.dt_max = dt_max;
  FireMixState fire{fire_options.alpha_start, 0};
  d.dt = dt_job;
  double previous = kinetic_energy(d) / n;
  bool decreased = false;
  for (int64_t k = 1; k <= q.max_relax_steps; ++k) {
    if (!sllod_step(d, nullptr)) return Error{"", d.failure};
    const double ke = kinetic_energy(d) / n;
    if (ke < previous) decreased = true;
    previous = ke;
    if (decreased && ke < q.e_th) {
      d.dt = dt_job;
      return k;
    }
    if (q.relax == Relaxation::kFire && !fire_mix(d, fire, fire_options)) {
      decreased = false;
      previous = 0.0;
    }
  }
  d.dt = dt_job;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "relaxation did not reach kinetic energy per disk < e_th = %g within %lld steps at strain %.9g "
                "(raise qs.max_relax_steps or e_th)",
                q.e_th, static_cast<long long>(q.max_relax_steps), d.s.strain);
  return Error{"qs.e_th", buf};
}

struct QsBlock {
  double S = 0, P = 0, S_kin = 0, P_kin = 0, ke = 0, z = 0, S_last = 0, max_overlap = 0;
  int64_t max_i = -1, max_j = -1, states = 0;
};

Status run_qs_blocks(const RunConfig& c, const RunHooks& hooks, Dynamics& d, RunOutcome& out,
                     const BlockPlan& plan, Clock::time_point t0) {
  const double area = d.s.L * d.s.L;
  const int64_t n = int64_t(d.s.size());
  const int64_t steps_at_start = d.steps;
  const double dt_max = dt_stability_limit(c.contact);
  for (int64_t b = int64_t(out.series.size()); b < plan.total_blocks; ++b) {
    if (auto st = begin_block(d); !st.ok()) return st;
    QsBlock blk;
    for (int64_t k = 0; k < plan.steps_per_block; ++k) {
      affine_shear(d, c.qs.dgamma);
      if (auto st = forces_after_move(d); !st.ok()) return st;
      auto relaxed = relax(d, c.qs, c.dt, dt_max);
      if (!relaxed.ok()) return relaxed.error();
      StepSample sample;  // the relaxed state's stress, at v = p (refresh never advances history)
      refresh_forces(d, &sample);
      const double S = -sample.contacts.sxy / area;
      blk.S += S;
      blk.S_last = S;
      blk.P += 0.5 * (sample.contacts.sxx + sample.contacts.syy) / area;
      blk.S_kin += -sample.kinetic.pxpy / area;
      blk.P_kin += 0.5 * sample.kinetic.p2 / area;
      blk.ke += 0.5 * sample.kinetic.p2;
      blk.z += 2.0 * double(sample.contacts.contacts) / double(n);
      if (sample.contacts.max_overlap_ratio > blk.max_overlap) {
        blk.max_overlap = sample.contacts.max_overlap_ratio;
        blk.max_i = sample.contacts.max_overlap_i;
        blk.max_j = sample.contacts.max_overlap_j;
      }
      ++blk.states;
    }
    if (auto st = check_health(d, blk.max_overlap, blk.max_i, blk.max_j, blk.ke / double(blk.states));
        !st.ok())
      return st;
    const double inv = 1.0 / double(blk.states);
    out.series.push_back(SeriesRow{d.s.strain, d.s.time, blk.S * inv, blk.P * inv, blk.S_kin * inv,
                                   blk.P_kin * inv, blk.ke * inv, blk.z * inv, blk.S_last});
    if (!report_block(c, hooks, d, out, plan, t0, steps_at_start)) {
      out.status = RunOutcome::Status::kCancelled;
      return Ok{};
    }
  }
  return Ok{};
}

}  // namespace

RunOutcome run_quasi_static(const RunConfig& c, const RunHooks& hooks, SystemState start, RunOutcome out,
                            int64_t steps, std::chrono::steady_clock::time_point t0) {
  const BlockPlan plan = plan_blocks(c);
  Dynamics d;
  auto fail = [&](const Error& e) {
    out.status = RunOutcome::Status::kFailed;
    out.error = e.to_string();
    return out;
  };
  // Relaxation is plain damped dynamics: no SLLOD term (gamma_dot = 0).
  if (auto st = load_dynamics(d, start, c.contact, 0.0, c.dt, c.threads, kDefaultSkin); !st.ok())
    return fail(st.error());
  d.steps = steps;
  if (auto st = run_qs_blocks(c, hooks, d, out, plan, t0); !st.ok()) {
    out.final_state = export_state(d);
    return fail(st.error());
  }
  out.final_state = export_state(d);
  if (out.status != RunOutcome::Status::kCancelled) out.status = RunOutcome::Status::kDone;
  finish_summary(c, plan, d.steps, t0, out);
  // One decorrelated sample per measured block: its last relaxed state (docs/quasi_static.md).
  int64_t jammed = 0, samples = 0;
  for (size_t k = size_t(plan.transient_blocks); k < out.series.size(); ++k) {
    ++samples;
    if (out.series[k].S_end > c.qs.s_th) ++jammed;
  }
  if (samples > 0) out.summary.jammed_fraction = double(jammed) / double(samples);
  out.summary.jammed_samples = samples;
  return out;
}

}  // namespace sj::dem
