// FIRE minimisation and the seeded preparation protocol.
#include "common/dem/prepare.hpp"

#include <algorithm>
#include <cmath>

#include "common/dem/packing.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/stability.hpp"
#include "common/dem/vector_width.hpp"

namespace sj::dem {
namespace {

// v = keep v + scale f, element-wise: the same bits in every vector width.
[[gnu::always_inline]] inline void mix_towards_body(double* __restrict v,
                                                    const double* __restrict f, int64_t n,
                                                    double keep, double scale) {
#pragma omp simd
  for (int64_t i = 0; i < n; ++i) v[i] = keep * v[i] + scale * f[i];
}
SJ_VECTOR_VARIANTS(void, mix_towards,
                   (double* v, const double* f, int64_t n, double keep, double scale),
                   (v, f, n, keep, scale))

}  // namespace

bool fire_mix(Dynamics& d, FireMixState& f, const FireOptions& o) {
  const size_t n = d.s.size();
  double power = 0, v2 = 0, f2 = 0;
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
    const double keep = 1 - f.alpha;
    mix_towards(d.s.px.data(), d.f.fx.data(), int64_t(n), keep, scale);
    mix_towards(d.s.py.data(), d.f.fy.data(), int64_t(n), keep, scale);
    if (d.frictional) {
      for (size_t i = 0; i < n; ++i) {
        const double I = 0.125 * d.s.diameter[i] * d.s.diameter[i];
        d.s.omega[i] = (1 - f.alpha) * d.s.omega[i] + scale * d.f.torque[i] / I;
      }
    }
    if (++f.downhill > o.delay) {
      d.dt = std::min(d.dt * o.f_inc, o.dt_max);
      f.alpha *= o.f_alpha;
    }
    return true;
  }
  d.dt *= o.f_dec;
  f.alpha = o.alpha_start;
  f.downhill = 0;
  std::fill(d.s.px.begin(), d.s.px.end(), 0.0);
  std::fill(d.s.py.begin(), d.s.py.end(), 0.0);
  if (d.frictional) std::fill(d.s.omega.begin(), d.s.omega.end(), 0.0);
  return false;
}

Result<FireReport> fire_minimize(Dynamics& d, const FireOptions& options) {
  const ContactParams kept = d.params;
  const double kept_dt = d.dt, kept_gdot = d.gamma_dot;
  d.params.eta_n = 0.0;
  d.params.eta_t = 0.0;
  d.gamma_dot = 0.0;
  FireOptions o = options;
  o.dt_max = std::min(o.dt_max, dt_stability_limit(d.params));
  d.dt = std::min(o.dt_start, o.dt_max);
  std::fill(d.s.px.begin(), d.s.px.end(), 0.0);
  std::fill(d.s.py.begin(), d.s.py.end(), 0.0);
  refresh_forces(d, nullptr);

  FireReport rep;
  FireMixState mix{o.alpha_start, 0};
  rep.max_force = residual(d).force;
  std::string runaway;
  while (rep.max_force >= o.force_tol && rep.iterations < o.max_iterations) {
    if (!sllod_step(d, nullptr)) {
      runaway = d.failure;
      break;
    }
    ++rep.iterations;
    fire_mix(d, mix, o);
    rep.max_force = residual(d).force;
  }
  rep.converged = rep.max_force < o.force_tol;
  d.params = kept;
  d.dt = kept_dt;
  d.gamma_dot = kept_gdot;
  d.s.time = 0.0;
  std::fill(d.s.px.begin(), d.s.px.end(), 0.0);
  std::fill(d.s.py.begin(), d.s.py.end(), 0.0);
  d.failure.clear();
  if (!runaway.empty())
    return Error{"", "preparation (FIRE) failed after " + std::to_string(rep.iterations) +
                         " iterations: " + runaway};
  refresh_forces(d, nullptr);
  return rep;
}

Result<PreparedStart> prepared_configuration(int64_t N, double phi, uint64_t seed,
                                             const ContactParams& params, int threads) {
  auto start = random_configuration(N, phi, seed);
  if (!start.ok()) return start.error();
  // The start is an elastic minimum of the frictionless energy whatever mu: friction only acts
  // once shear begins, and the state then carries no history (docs/quasi_static.md).
  ContactParams elastic = params;
  elastic.mu = 0.0;
  Dynamics d;
  if (auto st = load_dynamics(d, start.value(), elastic, 0.0, 0.05, threads, kPreparationSkin);
      !st.ok())
    return st.error();
  auto fire = fire_minimize(d, FireOptions{});
  if (!fire.ok()) return fire.error();
  PreparedStart out;
  out.state = export_state(d);
  out.state.time = 0.0;
  out.state.strain = 0.0;
  out.report = {fire.value().iterations, fire.value().max_force, fire.value().converged};
  return out;
}

}  // namespace sj::dem
