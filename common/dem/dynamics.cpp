// Velocity Verlet for dr/dt = p + gamma_dot y e_x, dp/dt = F - gamma_dot p_y e_x (m = 1).
// The dashpot needs v(t+dt) before it is known; it is predicted as p + dt * a(t), which keeps the
// scheme second order (tests/unit/dem/test_integrator.cpp measures the order). Spins (frictional
// path only) follow d omega/dt = tau / I with the same Verlet split and prediction.
#include "common/dem/dynamics.hpp"

#include <algorithm>
#include <cmath>

#include "common/dem/contact_history.hpp"

namespace sj::dem {
namespace {

// A peculiar speed above this (in sigma_0 per time unit) is a blown-up integration, not physics.
constexpr double kRunawaySpeed = 50.0;

void permute(SystemState& s, std::vector<int64_t>& id, const std::vector<int64_t>& perm) {
  auto apply = [&](std::vector<double>& v) {
    std::vector<double> out(v.size());
    for (size_t k = 0; k < perm.size(); ++k) out[k] = v[perm[k]];
    v.swap(out);
  };
  for (auto* v : {&s.x, &s.y, &s.px, &s.py, &s.omega, &s.diameter}) apply(*v);
  std::vector<int64_t> new_id(perm.size());
  for (size_t k = 0; k < perm.size(); ++k) new_id[k] = id[perm[k]];
  id.swap(new_id);
}

ForceInput force_input(const Dynamics& d) {
  return ForceInput{d.s.x.data(), d.s.y.data(), d.vx_pred.data(), d.vy_pred.data(),
                    d.s.diameter.data(), int64_t(d.s.size())};
}

// Moment of inertia of a uniform disk of mass 1 (model.md default).
inline double inv_inertia(double diameter) { return 8.0 / (diameter * diameter); }

// One force evaluation; on the frictional path the stick rule's history goes to ut_next.
void compute(Dynamics& d, StepSample* sample) {
  ContactSums* sums = sample ? &sample->contacts : nullptr;
  if (d.frictional) {
    d.ut_next.resize(d.ut.size());
    const FrictionInput fr{d.omega_pred.data(), d.ut.data(), d.ut_next.data(), d.dt};
    if (sample) {
      frictional_forces<true>(force_input(d), fr, d.list, d.box, d.params, d.gamma_dot, d.f, sums,
                              d.threads, d.ws);
    } else {
      frictional_forces<false>(force_input(d), fr, d.list, d.box, d.params, d.gamma_dot, d.f, nullptr,
                               d.threads, d.ws);
    }
  } else if (sample) {
    frictionless_forces<true>(force_input(d), d.list, d.box, d.params, d.gamma_dot, d.f, sums,
                              d.threads, d.ws);
  } else {
    frictionless_forces<false>(force_input(d), d.list, d.box, d.params, d.gamma_dot, d.f, nullptr,
                               d.threads, d.ws);
  }
}

// Rebuilds the list in the current storage order, carrying the history over by pair.
Status rebuild_list(Dynamics& d) {
  const int64_t n = int64_t(d.s.size());
  std::vector<int32_t> old_start, old_partner;
  if (d.frictional) {
    old_start = d.list.row_start;
    old_partner = d.list.partner;
  }
  if (auto st = build_neighbor_list(d.s.x.data(), d.s.y.data(), d.s.diameter.data(), n, d.box,
                                    d.s.strain, d.list);
      !st.ok())
    return st;
  if (d.frictional) {
    std::vector<double> carried;
    carry_history(old_start, old_partner, d.ut, d.list, carried);
    d.ut.swap(carried);
  }
  return Ok{};
}

// A state in original order becomes the working system: sorted by cell, listed, history imported,
// forces from (r, p, omega, history) alone.
Status start_from(Dynamics& d, SystemState canonical) {
  const int64_t n = int64_t(canonical.size());
  double d_max = 0;
  for (double v : canonical.diameter) d_max = std::max(d_max, v);
  std::vector<TangentialContact> contacts;
  contacts.swap(canonical.contacts);
  d.s = std::move(canonical);
  d.id.resize(n);
  for (int64_t i = 0; i < n; ++i) d.id[i] = i;
  permute(d.s, d.id, spatial_order(d.s.x.data(), d.s.y.data(), n, d.s.L, d_max + d.list.skin));
  d.box.set_strain(d.s.strain);
  if (auto st = build_neighbor_list(d.s.x.data(), d.s.y.data(), d.s.diameter.data(), n, d.box,
                                    d.s.strain, d.list);
      !st.ok())
    return st;
  if (d.frictional) {
    import_contacts(contacts, d.id, d.list, d.ut);
    d.inv_inertia.resize(n);
    for (int64_t i = 0; i < n; ++i) d.inv_inertia[i] = inv_inertia(d.s.diameter[i]);
  }
  return refresh_forces(d, nullptr);
}

}  // namespace

Status load_dynamics(Dynamics& d, const SystemState& state, const ContactParams& params,
                     double gamma_dot, double dt, int threads, double skin) {
  d.s = state;
  const size_t n = state.size();
  if (d.s.omega.size() != n) d.s.omega.assign(n, 0.0);
  d.id.resize(n);
  for (size_t i = 0; i < n; ++i) d.id[i] = int64_t(i);
  d.params = params;
  d.gamma_dot = gamma_dot;
  d.dt = dt;
  d.threads = std::max(1, threads);
  d.list = NeighborList{};
  d.list.skin = skin;
  d.box = LeesEdwardsBox(state.L, state.strain);
  d.frictional = params.mu > 0;
  d.ut.clear();
  d.failure.clear();
  return start_from(d, state);
}

SystemState export_state(const Dynamics& d) {
  SystemState out;
  const size_t n = d.s.size();
  resize_state(out, n);
  for (size_t k = 0; k < n; ++k) {
    const int64_t i = d.id[k];
    out.x[i] = d.s.x[k];
    out.y[i] = d.s.y[k];
    out.px[i] = d.s.px[k];
    out.py[i] = d.s.py[k];
    out.omega[i] = d.s.omega[k];
    out.diameter[i] = d.s.diameter[k];
  }
  out.L = d.s.L;
  out.strain = d.s.strain;
  out.time = d.s.time;
  if (d.frictional) out.contacts = export_contacts(d.ut, d.id, d.list);
  return out;
}

// Sorting from the original order makes the storage order a function of positions only.
Status begin_block(Dynamics& d) { return start_from(d, export_state(d)); }

Status refresh_forces(Dynamics& d, StepSample* sample) {
  d.vx_pred = d.s.px;
  d.vy_pred = d.s.py;
  if (d.frictional) d.omega_pred = d.s.omega;
  compute(d, sample);
  if (sample) sample->kinetic = kinetic_sums(d.s.px.data(), d.s.py.data(), int64_t(d.s.size()), d.threads);
  return Ok{};
}

namespace {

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
    vmax2 = std::max(vmax2, pxh * pxh + pyh * pyh);
  }
  if constexpr (kFric) {
    double* w = d.s.omega.data();
    const double* tq = d.f.torque.data();
    const double* inv_i = d.inv_inertia.data();
    d.omega_pred.resize(n);
    double* wp = d.omega_pred.data();
    for (int64_t i = 0; i < n; ++i) {
      const double alpha = tq[i] * inv_i[i];
      wp[i] = w[i] + dt * alpha;
      w[i] += half_dt * alpha;
    }
  }
  if (!(vmax2 < kRunawaySpeed * kRunawaySpeed)) {  // also catches NaN
    d.failure = "kinetic energy runaway: a disk's peculiar speed reached " + std::to_string(std::sqrt(vmax2)) +
                " at step " + std::to_string(d.steps + 1) + " (dt too large or overlaps too deep?)";
    return false;
  }
  d.list.drift_bound += dt * std::sqrt(vmax2);
  if (needs_rebuild(d.list, d.s.strain)) {
    auto st = rebuild_list(d);
    if (!st.ok()) {
      d.failure = st.error().to_string();
      return false;
    }
  }
  compute(d, sample);
  if constexpr (kFric) {
    d.ut.swap(d.ut_next);  // only a time step makes the stick rule's result the state's history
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
  if (sample) sample->kinetic = kinetic_sums(px, py, n, d.threads);
  d.s.time += dt;
  ++d.steps;
  return true;
}

}  // namespace

bool sllod_step(Dynamics& d, StepSample* sample) {
  return d.frictional ? step<true>(d, sample) : step<false>(d, sample);
}

void affine_shear(Dynamics& d, double dgamma) {
  const int64_t n = int64_t(d.s.size());
  if (d.frictional) {
    affine_history(d.s.x.data(), d.s.y.data(), d.s.diameter.data(), n, d.box, d.params, dgamma, d.list,
                   d.ut);
  }
  d.s.strain += dgamma;
  d.box.set_strain(d.s.strain);
  for (int64_t i = 0; i < n; ++i) {
    d.s.x[i] += dgamma * d.s.y[i];
    d.box.wrap(d.s.x[i], d.s.y[i]);
  }
  // The affine move displaces pairs by at most dgamma * r_list: account for it in the criterion.
}

Status forces_after_move(Dynamics& d) {
  if (needs_rebuild(d.list, d.s.strain)) {
    if (auto st = rebuild_list(d); !st.ok()) return st;
  }
  return refresh_forces(d, nullptr);
}

double kinetic_energy(const Dynamics& d) {
  double ke = 0;
  for (size_t i = 0; i < d.s.size(); ++i) ke += d.s.px[i] * d.s.px[i] + d.s.py[i] * d.s.py[i];
  if (d.frictional) {
    for (size_t i = 0; i < d.s.size(); ++i)
      ke += d.s.omega[i] * d.s.omega[i] / inv_inertia(d.s.diameter[i]);
  }
  return 0.5 * ke;
}

int64_t first_non_finite(const Dynamics& d) {
  int64_t worst = -1;
  for (size_t k = 0; k < d.s.size(); ++k) {
    if (!std::isfinite(d.s.x[k]) || !std::isfinite(d.s.y[k]) || !std::isfinite(d.s.px[k]) ||
        !std::isfinite(d.s.py[k]) || !std::isfinite(d.s.omega[k])) {
      if (worst < 0 || d.id[k] < worst) worst = d.id[k];
    }
  }
  return worst;
}

}  // namespace sj::dem
