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

template <bool kFric>
bool step(Dynamics& d, StepSample* sample) {
  const int64_t n = int64_t(d.s.size());
  const double dt = d.dt, g = d.gamma_dot;
  double* x = d.s.x.data();
  double* y = d.s.y.data();
  double* px = d.s.px.data();
  double* py = d.s.py.data();
  double* fx = d.f.fx.data();
  double* fy = d.f.fy.data();
  double* vxp = d.vx_pred.data();
  double* vyp = d.vy_pred.data();

  // The new strain first: a disk crossing the seam during this drift is shifted by the new offset.
  d.s.strain += g * dt;
  d.box.set_strain(d.s.strain);
  const LeesEdwardsBox box = d.box;
  const double runaway2 = kRunawaySpeed * kRunawaySpeed * stiffest_spring(d.params);
  const DriftArrays arrays{x, y, px, py, fx, fy, vxp, vyp};
  if constexpr (kFric) d.d_omega_pred.resize(n);
  // Disks [begin, end): the translational half, and the spin half on the frictional path; the
  // largest speed^2 and rim speed^2 join v2 and rim2.
  auto drift_part = [&](int64_t begin, int64_t end, double& v2, double& rim2) {
    v2 = std::max(v2, drift_range(arrays, begin, end, dt, g, box));
    if constexpr (kFric) {
      rim2 = std::max(rim2,
                      spin_drift_range(d.s.omega.data(), d.d_omega_pred.data(), d.f.torque.data(),
                                       d.inv_inertia.data(), d.s.diameter.data(), begin, end, dt));
    }
  };
  double vmax2 = 0, spin_max2 = 0;
  if (d.threads <= 1) {
    drift_part(0, n, vmax2, spin_max2);
  } else {
    // The force kernel's ranges (each thread drifts the disks it will then own).
    const int parts = d.list.partitions;
    std::vector<double> v2(parts, 0.0), rim2(parts, 0.0);
    run_parts(d.team.get(), parts, [&](int t) {
      const RowRange r = d.list.part(t);
      drift_part(r.begin, r.end, v2[t], rim2[t]);
    });
    for (int t = 0; t < parts; ++t) {
      vmax2 = std::max(vmax2, v2[t]);
      spin_max2 = std::max(spin_max2, rim2[t]);
    }
  }
  d.f.zeroed = true;  // the drift consumed every force (and torque): drift.hpp
  if (!(vmax2 < runaway2)) {
    d.failure = runaway_message("a disk's peculiar speed", std::sqrt(vmax2), d.steps + 1);
    return false;
  }
  // The spin modes of sticking contacts are the stiffest of the system (stability.hpp): the
  // speed they give the contact points, |omega| sigma / 2, is watched like the translational one.
  if (kFric && !(spin_max2 < runaway2)) {
    d.failure = runaway_message("a disk's rim speed from spin", std::sqrt(spin_max2), d.steps + 1);
    return false;
  }
  d.list.add_drift(dt * std::sqrt(vmax2));
  if (needs_rebuild(d.list, d.s.strain)) {
    auto st = rebuild_list(d);
    if (!st.ok()) {
      d.failure = st.error().to_string();
      return false;
    }
  }
  // The second half kick (p, and omega on the frictional path) happens inside the force loop.
  compute_forces(d, sample ? &sample->contacts : nullptr, true);
  if constexpr (kFric) {
    // Only a time step makes the stick rule's result the state's history.
    d.ut.swap(d.ut_next);
    d.vt.swap(d.vt_next);
  }
  d.s.time += dt;
  ++d.steps;
  return true;
}

}  // namespace

bool sllod_step(Dynamics& d, StepSample* sample) {
  const bool ok = d.frictional ? step<true>(d, sample) : step<false>(d, sample);
  // The contact sums are the step's end evaluation; the kinetic sums follow its last kick.
  if (ok && sample) sample->kinetic = kinetic_of(d);
  return ok;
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
