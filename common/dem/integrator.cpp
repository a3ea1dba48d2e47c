// Velocity Verlet for dr/dt = p + gamma_dot y e_x, dp/dt = F - gamma_dot p_y e_x (m = 1).
// The dashpot needs v(t+dt) before it is known; it is predicted as p + dt * a(t), which keeps the
// scheme second order (tests/unit/dem/test_integrator.cpp measures the order). Spins (frictional
// path only) follow d omega/dt = tau / I with the same Verlet split and prediction, and the
// tangential history takes the trapezoid of the slip velocity over the step (contact_law.hpp).
#include "common/dem/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/dem/contact_history.hpp"
#include "common/dem/drift.hpp"
#include "common/dem/row_partition.hpp"
#include "common/dem/stability.hpp"

namespace sj::dem {
namespace {

std::string runaway_message(const char* what, double speed, int64_t step) {
  return std::string("kinetic energy runaway: ") + what + " reached " + std::to_string(speed) +
         " at step " + std::to_string(step) + " (dt too large or overlaps too deep?)";
}

// The first half of the step about to start, at its strain, on the working system's arrays.
FirstHalf first_half_of(Dynamics& d, const LeesEdwardsBox& box) {
  FirstHalf h;
  h.a = DriftArrays{d.s.x.data(),  d.s.y.data(),  d.s.px.data(),    d.s.py.data(),
                    d.f.fx.data(), d.f.fy.data(), d.vx_pred.data(), d.vy_pred.data()};
  if (d.frictional) {
    h.omega = d.s.omega.data();
    h.d_omega_pred = d.d_omega_pred.data();
    h.torque = d.f.torque.data();
    h.inv_inertia = d.inv_inertia.data();
    h.diameter = d.s.diameter.data();
  }
  h.box = box;
  h.dt = d.dt;
  h.gamma_dot = d.gamma_dot;
  return h;
}

// The step's first half, or, after a step that did it in its force loop (d.drifted_ahead), the
// peaks that it found.
DriftPeaks first_half(Dynamics& d, const FirstHalf& h) {
  const int64_t n = int64_t(d.s.size());
  DriftPeaks peaks;
  if (d.drifted_ahead) {
    d.drifted_ahead = false;
    peaks = d.ws.next_peaks;
  } else if (d.threads <= 1) {
    first_half_range(h, 0, n, peaks);
  } else {
    // The force kernel's ranges (each thread drifts the disks it will then own).
    const int parts = d.list.partitions;
    std::vector<DriftPeaks> part_peaks(parts);
    run_parts(d.team.get(), parts, [&](int t) {
      const RowRange r = d.list.part(t);
      first_half_range(h, r.begin, r.end, part_peaks[t]);
    });
    for (const DriftPeaks& p : part_peaks) peaks.join(p);
  }
  return peaks;
}

// drift_next: the force loop also does the next step's first half behind its kicks (forces.hpp
// ForceWorkspace::next_half), so the caller must make the next step follow at once. Only with
// one part: with more, a part's disks are read by the others until the pass ends (the ways
// around that measured on 2 threads, none kept: docs/engine.md "Integrator").
template <bool kFric>
bool step(Dynamics& d, StepSample* sample, bool drift_next_asked) {
  const bool drift_next = drift_next_asked && d.list.partitions == 1;
  const int64_t n = int64_t(d.s.size());
  const double dt = d.dt, g = d.gamma_dot;

  // The new strain first: a disk crossing the seam during this drift is shifted by the new offset.
  d.s.strain += g * dt;
  d.box.set_strain(d.s.strain);
  const double runaway2 = kRunawaySpeed * kRunawaySpeed * stiffest_spring(d.params);
  if constexpr (kFric) d.d_omega_pred.resize(n);
  const DriftPeaks peaks = first_half(d, first_half_of(d, d.box));
  d.f.zeroed = true;  // the drift consumed every force (and torque): drift.hpp
  if (!(peaks.v2 < runaway2)) {
    d.failure = runaway_message("a disk's peculiar speed", std::sqrt(peaks.v2), d.steps + 1);
    return false;
  }
  // The spin modes of sticking contacts are the stiffest of the system (stability.hpp): the
  // speed they give the contact points, |omega| sigma / 2, is watched like the translational one.
  if (kFric && !(peaks.rim2 < runaway2)) {
    d.failure = runaway_message("a disk's rim speed from spin", std::sqrt(peaks.rim2), d.steps + 1);
    return false;
  }
  d.list.add_drift(dt * std::sqrt(peaks.v2));
  if (needs_rebuild(d.list, d.s.strain)) {
    auto st = rebuild_list(d);
    if (!st.ok()) {
      d.failure = st.error().to_string();
      return false;
    }
  }
  // The second half kick (p, and omega on the frictional path) happens inside the force loop, and
  // with drift_next the next step's first half behind it, at the next step's strain (the same
  // sum as that step's own d.s.strain += g * dt).
  FirstHalf next;
  if (drift_next) {
    LeesEdwardsBox next_box = d.box;
    next_box.set_strain(d.s.strain + g * dt);
    next = first_half_of(d, next_box);
    d.ws.next_half = &next;
  }
  compute_forces(d, sample ? &sample->contacts : nullptr, true);
  d.ws.next_half = nullptr;
  d.drifted_ahead = drift_next;
  if constexpr (kFric) {
    // Only a time step makes the stick rule's result the state's history.
    d.ut.swap(d.ut_next);
    d.vt.swap(d.vt_next);
  }
  d.s.time += dt;
  ++d.steps;
  return true;
}

bool one_step(Dynamics& d, StepSample* sample, bool drift_next) {
  return d.frictional ? step<true>(d, sample, drift_next) : step<false>(d, sample, drift_next);
}

}  // namespace

bool sllod_step(Dynamics& d, StepSample* sample) { return sllod_steps(d, 1, sample); }

bool sllod_steps(Dynamics& d, int64_t count, StepSample* sample) {
  for (int64_t k = 0; k < count; ++k) {
    const bool last = k + 1 == count;
    // A failing step fails before its force pass, so it never leaves the next one drifted.
    if (!one_step(d, last ? sample : nullptr, !last)) return false;
  }
  // The contact sums are the last step's end evaluation; the kinetic sums follow its last kick.
  if (sample) sample->kinetic = kinetic_of(d);
  return true;
}

void affine_shear(Dynamics& d, double dgamma) {
  const int64_t n = int64_t(d.s.size());
  if (d.frictional) {
    // In outer order; the contacts it updates are all in the near list, which is valid at these
    // positions (the last evaluation's), so the round trip loses none.
    std::vector<double> ut = near_to_outer(d.list, d.ut);
    affine_history(d.s.x.data(), d.s.y.data(), d.s.diameter.data(), n, d.box, d.params, dgamma,
                   d.list, ut);
    d.ut = outer_to_near(d.list, ut);
  }
  d.s.strain += dgamma;
  d.box.set_strain(d.s.strain);
  for (int64_t i = 0; i < n; ++i) {
    d.s.x[i] += dgamma * d.s.y[i];
    d.box.wrap(d.s.x[i], d.s.y[i]);
  }
}

}  // namespace sj::dem
