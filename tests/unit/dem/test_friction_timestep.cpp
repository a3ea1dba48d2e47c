// Friction and the time step (issue 9 item 2): the time-consistent tangential spring makes the
// scheme second order for sticking contacts (the spring lagged by one step made it first order),
// and friction never injects energy into a dense, damped, fully sticking packing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/dem/dynamics.hpp"
#include "common/dem/prepare.hpp"
#include "common/dem/rng.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/stress.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;
using sj::test::mechanical_energy;

namespace {

// 16 equal disks on a compressed square lattice (overlap 0.05) with random momenta and spins:
// under a slow shear all 32 contacts persist and stick, so the trajectory is smooth.
SystemState spinning_lattice(uint64_t seed) {
  std::vector<double> x, y;
  const double a = 0.95;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      x.push_back((c + 0.5) * a);
      y.push_back((r + 0.5) * a);
    }
  auto s = sj::test::make_state(4 * a, x, y, std::vector<double>(16, 1.0));
  Rng rng(seed);
  for (size_t i = 0; i < s.size(); ++i) {
    s.px[i] = 0.05 * (rng.uniform() - 0.5);
    s.py[i] = 0.05 * (rng.uniform() - 0.5);
    s.omega[i] = 0.2 * (rng.uniform() - 0.5);
  }
  return s;
}

struct Trajectory {
  SystemState end;
  double S_end = 0;  // virial shear stress of the last step
};

Trajectory integrate(const SystemState& s0, const ContactParams& p, double gamma_dot, double dt,
                     double T) {
  Dynamics d;
  EXPECT_TRUE(load_dynamics(d, s0, p, gamma_dot, dt, 1, kDefaultSkin).ok());
  const int64_t steps = std::llround(T / dt);
  StepSample sample;
  for (int64_t k = 0; k < steps; ++k) {
    EXPECT_TRUE(sllod_step(d, k + 1 == steps ? &sample : nullptr)) << d.failure;
  }
  return {export_state(d), shear_stress(sample.contacts, d.s.L * d.s.L)};
}

// Largest difference of position, momentum or spin of any disk.
double distance(const SystemState& a, const SystemState& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    double dx = a.x[i] - b.x[i];
    dx -= a.L * std::round(dx / a.L);
    m = std::max({m, std::abs(dx), std::abs(a.y[i] - b.y[i]), std::abs(a.px[i] - b.px[i]),
                  std::abs(a.py[i] - b.py[i]), std::abs(a.omega[i] - b.omega[i])});
  }
  return m;
}

TEST(FrictionTimeStep, StickingContactsConvergeAtSecondOrderFromTheDefaultDt) {
  ContactParams p;
  p.mu = 1e3;                                          // every contact sticks
  const double dt = 0.025, gamma_dot = 0.03, T = 4.0;  // the frictional default dt; strain 0.12
  const SystemState s0 = spinning_lattice(1);
  const Trajectory a = integrate(s0, p, gamma_dot, dt, T);
  const Trajectory b = integrate(s0, p, gamma_dot, dt / 2, T);
  const Trajectory c = integrate(s0, p, gamma_dot, dt / 4, T);
  // The springs carry real load: all contacts kept, a history far from zero.
  ASSERT_EQ(c.end.contacts.size(), 32u);
  double u_max = 0;
  for (const auto& k : c.end.contacts) u_max = std::max(u_max, std::abs(k.u_t));
  EXPECT_GT(u_max, 0.02);
  // Second order: (e(dt) - e(dt/4)) / (e(dt/2) - e(dt/4)) = (1 - 1/16) / (1/4 - 1/16) = 5
  // (first order: 3). Measured: 4.998 for the state, 5.45 for S. The spring lagged by one step
  // (trial force from u_t instead of u_t + du, tried in a scratch build of this case) gave 3.10
  // and 3.00, and an S error of 4e-3 of S instead of 4e-8.
  const double state_ratio = distance(a.end, c.end) / distance(b.end, c.end);
  const double dS_a = a.S_end - c.S_end, dS_b = b.S_end - c.S_end;
  std::printf("state ratio %.4f (difference %.3g); S ratio %.4f (S %.12g, S(dt)-S(dt/4) %.3g)\n",
              state_ratio, distance(a.end, c.end), dS_a / dS_b, c.S_end, dS_a);
  EXPECT_GT(distance(a.end, c.end), 1e-6);              // far above rounding (1e-16)
  EXPECT_GT(std::abs(dS_a), 1e-9 * std::abs(c.S_end));  // S's rounding is ~1e-15 of it
  EXPECT_NEAR(state_ratio, 5.0, 0.4);
  EXPECT_NEAR(dS_a / dS_b, 5.0, 1.0);
  EXPECT_LT(std::abs(dS_a), 1e-6 * std::abs(c.S_end));
}

TEST(FrictionTimeStep, ReleasedStickingPackingNeverGainsEnergy) {
  // A dense packing sheared with mu = 1e3 (every contact sticks) loads its tangential springs;
  // released (gamma_dot = 0) it relaxes, and its mechanical energy falls at every step. With
  // dt = 0.005 no step raises it (at the default 0.025 the scheme's own O(dt^2) energy error
  // shows as one rise of 2e-5 of it in 400 steps, not friction's doing).
  auto start = prepared_configuration(64, 0.9, 3, ContactParams{}, 1);
  ASSERT_TRUE(start.ok());
  ContactParams p;
  p.mu = 1e3;
  Dynamics d;
  ASSERT_TRUE(load_dynamics(d, start.value().state, p, 1e-2, 0.025, 1, kDefaultSkin).ok());
  for (int k = 0; k < 200; ++k) ASSERT_TRUE(sllod_step(d, nullptr)) << d.failure;
  d.gamma_dot = 0.0;
  d.dt = 0.005;
  SystemState s = export_state(d);
  double spring_t = 0;
  for (const auto& c : s.contacts) spring_t += 0.5 * p.k_t * c.u_t * c.u_t;
  const double e0 = mechanical_energy(s, p);
  EXPECT_GT(spring_t, 1e-3 * e0);  // friction holds a share of the energy
  double previous = e0;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_TRUE(sllod_step(d, nullptr)) << d.failure;
    const double e = mechanical_energy(export_state(d), p);
    ASSERT_LE(e, previous + 1e-12 * e0) << "step " << k;
    previous = e;
  }
  EXPECT_LT(previous, e0 - 1e-4 * e0);
}

}  // namespace
