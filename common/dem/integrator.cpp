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
  const double dt = d.dt, half_dt = 0.5 * d.dt, g = d.gamma_dot;
  double* x = d.s.x.data();
  double* y = d.s.y.data();
  double* px = d.s.px.data();
  double* py = d.s.py.data();
  const double* fx = d.f.fx.data();
  const double* fy = d.f.fy.data();
  double* vxp = d.vx_pred.data();
  double* vyp = d.vy_pred.data();

  // The new strain first: a disk crossing the seam during this drift is shifted by the new offset.
  d.s.strain += g * dt;
  d.box.set_strain(d.s.strain);
  const LeesEdwardsBox box = d.box;
  const double runaway2 = kRunawaySpeed * kRunawaySpeed * stiffest_spring(d.params);
  double vmax2 = 0;
#pragma omp parallel for schedule(static) num_threads(d.threads) reduction(max : vmax2) if (d.threads > 1)
  for (int64_t i = 0; i < n; ++i) {
    const double ax = fx[i] - g * py[i], ay = fy[i];
    const double pxh = px[i] + half_dt * ax, pyh = py[i] + half_dt * ay;
    vxp[i] = px[i] + dt * ax;
    vyp[i] = py[i] + dt * ay;
    const double y_old = y[i], y_new = y_old + dt * pyh;
    double xn = x[i] + dt * (pxh + g * 0.5 * (y_old + y_new));  // streaming at the midpoint height
    double yn = y_new;
    box.wrap(xn, yn);
    x[i] = xn;
    y[i] = yn;
    px[i] = pxh;
    py[i] = pyh;
    // A NaN would vanish in std::max: count it as infinitely fast, so the check below sees it.
    const double v2 = pxh * pxh + pyh * pyh;
    vmax2 = std::max(vmax2, v2 == v2 ? v2 : HUGE_VAL);
  }
  if (!(vmax2 < runaway2)) {
    d.failure = runaway_message("a disk's peculiar speed", std::sqrt(vmax2), d.steps + 1);
    return false;
  }
  if constexpr (kFric) {
    double* w = d.s.omega.data();
    const double* tq = d.f.torque.data();
    const double* inv_i = d.inv_inertia.data();
    const double* dia = d.s.diameter.data();
    d.omega_pred.resize(n);
    double* wp = d.omega_pred.data();
    // The spin modes of sticking contacts are the stiffest of the system (stability.hpp): watch
    // the speed they give the contact points, |omega| sigma / 2, like the translational speed.
    double spin_max2 = 0;
    for (int64_t i = 0; i < n; ++i) {
      const double alpha = tq[i] * inv_i[i];
      wp[i] = w[i] + dt * alpha;
      w[i] += half_dt * alpha;
      const double rim = 0.5 * dia[i] * w[i];
      spin_max2 = std::max(spin_max2, rim == rim ? rim * rim : HUGE_VAL);
    }
    if (!(spin_max2 < runaway2)) {
      d.failure = runaway_message("a disk's rim speed from spin", std::sqrt(spin_max2), d.steps + 1);
      return false;
    }
  }
  d.list.add_drift(dt * std::sqrt(vmax2));
  if (needs_rebuild(d.list, d.s.strain)) {
    auto st = rebuild_list(d);
    if (!st.ok()) {
      d.failure = st.error().to_string();
      return false;
    }
  }
  compute_forces(d, sample ? &sample->contacts : nullptr);
  if constexpr (kFric) {
    // Only a time step makes the stick rule's result the state's history.
    d.ut.swap(d.ut_next);
    d.vt.swap(d.vt_next);
    double* w = d.s.omega.data();
    const double* tq = d.f.torque.data();
    const double* inv_i = d.inv_inertia.data();
    for (int64_t i = 0; i < n; ++i) w[i] += half_dt * tq[i] * inv_i[i];
  }
  fx = d.f.fx.data();
  fy = d.f.fy.data();
#pragma omp parallel for schedule(static) num_threads(d.threads) if (d.threads > 1)
  for (int64_t i = 0; i < n; ++i) {
    const double pyn = py[i] + half_dt * fy[i];
    px[i] = px[i] + half_dt * (fx[i] - g * pyn);
    py[i] = pyn;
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
    affine_history(d.s.x.data(), d.s.y.data(), d.s.diameter.data(), n, d.box, d.params, dgamma,
                   d.list, d.ut);
  }
  d.s.strain += dgamma;
  d.box.set_strain(d.s.strain);
  for (int64_t i = 0; i < n; ++i) {
    d.s.x[i] += dgamma * d.s.y[i];
    d.box.wrap(d.s.x[i], d.s.y[i]);
  }
}

}  // namespace sj::dem
