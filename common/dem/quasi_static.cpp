// Quasi-static shear driver (spec/model.md "Quasi-static shear", docs/quasi_static.md): affine
// steps, each followed by a relaxation until the kinetic energy per disk is below e_th.
#include <algorithm>
#include <cmath>
#include <string>

#include "common/dem/block_average.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/stability.hpp"

namespace sj::dem {
namespace {

using Clock = std::chrono::steady_clock;

// FIRE constants (Bitzek et al., PRL 97, 170201 (2006)); the time step starts at the job's dt and
// grows at most to the integrator's stability limit (the dashpots stay on).
struct FireState {
  double alpha = 0.1;
  int downhill = 0;
  static constexpr double kAlphaStart = 0.1, kFAlpha = 0.99, kFInc = 1.1, kFDec = 0.5;
  static constexpr int kDelay = 5;
};

// FIRE's velocity mixing on the translational and (frictional path) rotational degrees of
// freedom. Returns false when the power went negative and the velocities were zeroed.
bool fire_mix(Dynamics& d, FireState& f, double dt_max) {
  const size_t n = d.s.size();
  double power = 0, v2 = 0, f2 = 0;  // serial sums: fixed order, deterministic
  for (size_t i = 0; i < n; ++i) {
    power += d.f.fx[i] * d.s.px[i] + d.f.fy[i] * d.s.py[i];
    v2 += d.s.px[i] * d.s.px[i] + d.s.py[i] * d.s.py[i];
    f2 += d.f.fx[i] * d.f.fx[i] + d.f.fy[i] * d.f.fy[i];
  }
  if (d.frictional) {
    for (size_t i = 0; i < n; ++i) {
      const double I = 0.125 * d.s.diameter[i] * d.s.diameter[i];
      power += d.f.torque[i] * d.s.omega[i];
      v2 += I * d.s.omega[i] * d.s.omega[i];
      f2 += d.f.torque[i] * d.f.torque[i] / I;
    }
  }
  if (power > 0) {
    const double scale = f2 > 0 ? f.alpha * std::sqrt(v2 / f2) : 0.0;
    for (size_t i = 0; i < n; ++i) {
      d.s.px[i] = (1 - f.alpha) * d.s.px[i] + scale * d.f.fx[i];
      d.s.py[i] = (1 - f.alpha) * d.s.py[i] + scale * d.f.fy[i];
    }
    if (d.frictional) {
      for (size_t i = 0; i < n; ++i) {
        const double I = 0.125 * d.s.diameter[i] * d.s.diameter[i];
        d.s.omega[i] = (1 - f.alpha) * d.s.omega[i] + scale * d.f.torque[i] / I;
      }
    }
    if (++f.downhill > FireState::kDelay) {
      d.dt = std::min(d.dt * FireState::kFInc, dt_max);
      f.alpha *= FireState::kFAlpha;
    }
    return true;
  }
  d.dt *= FireState::kFDec;
  f.alpha = FireState::kAlphaStart;
  f.downhill = 0;
  std::fill(d.s.px.begin(), d.s.px.end(), 0.0);
  std::fill(d.s.py.begin(), d.s.py.end(), 0.0);
  if (d.frictional) std::fill(d.s.omega.begin(), d.s.omega.end(), 0.0);
  return false;
}

// Relaxes after an affine step. The criterion "KE per disk < e_th" is tested only once the kinetic
// energy has decreased at least once since the step (or since a FIRE reset): right after the step
// the system starts from rest, and its first steps have a small KE although it is far from
// balance. Returns the number of MD steps, or an error when the cap is reached.
Result<int64_t> relax(Dynamics& d, const QuasiStaticParams& q, double dt_job, double dt_max) {
  const double n = double(d.s.size());
  FireState fire;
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
    if (q.relax == Relaxation::kFire && !fire_mix(d, fire, dt_max)) {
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
