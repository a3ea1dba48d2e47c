// SLLOD velocity Verlet: order of convergence, energy and momentum conservation, and the
// streaming profile being a steady solution.
#include <gtest/gtest.h>

#include <cmath>

#include "common/dem/dynamics.hpp"
#include "common/dem/prepare.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;

namespace {

// 16 equal disks on a compressed square lattice (each touches 4 neighbours, overlap 0.05):
// contacts persist for the whole run, so the dynamics is smooth and the order is clean.
SystemState lattice(uint64_t seed) {
  std::vector<double> x, y, d;
  const double a = 0.95;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      x.push_back((c + 0.5) * a);
      y.push_back((r + 0.5) * a);
      d.push_back(1.0);
    }
  auto s = sj::test::make_state(4 * a, x, y, d);
  Rng rng(seed);
  for (size_t i = 0; i < s.size(); ++i) {
    s.px[i] = 2e-3 * (rng.uniform() - 0.5);
    s.py[i] = 2e-3 * (rng.uniform() - 0.5);
  }
  return s;
}

SystemState integrate(const SystemState& s0, const ContactParams& p, double gdot, double dt, double T) {
  Dynamics d;
  EXPECT_TRUE(load_dynamics(d, s0, p, gdot, dt, 1, 0.2).ok());
  const int steps = int(std::llround(T / dt));
  for (int k = 0; k < steps; ++k) EXPECT_TRUE(sllod_step(d, nullptr));
  return export_state(d);
}

double distance(const SystemState& a, const SystemState& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    double dx = a.x[i] - b.x[i];
    dx -= a.L * std::round(dx / a.L);
    m = std::max({m, std::abs(dx), std::abs(a.y[i] - b.y[i]), std::abs(a.px[i] - b.px[i]),
                  std::abs(a.py[i] - b.py[i])});
  }
  return m;
}

TEST(Integrator, SecondOrderWithDashpotsAndShear) {
  ContactParams p;
  p.eta_n = 0.5;
  const SystemState s0 = lattice(1);
  const double T = 4.0, gdot = 0.01;
  const SystemState ref = integrate(s0, p, gdot, 0.08 / 64, T);
  const double e1 = distance(integrate(s0, p, gdot, 0.08, T), ref);
  const double e2 = distance(integrate(s0, p, gdot, 0.04, T), ref);
  const double e3 = distance(integrate(s0, p, gdot, 0.02, T), ref);
  const double order12 = std::log2(e1 / e2), order23 = std::log2(e2 / e3);
  EXPECT_GT(order12, 1.8) << e1 << " " << e2;
  EXPECT_GT(order23, 1.8) << e2 << " " << e3;
  EXPECT_LT(order23, 2.3);
}

double energy(const SystemState& s, const ContactParams& p) {
  double ke = 0;
  for (size_t i = 0; i < s.size(); ++i) ke += 0.5 * (s.px[i] * s.px[i] + s.py[i] * s.py[i]);
  return ke + sj::test::brute_force(s, p, 0.0).potential;
}

TEST(Integrator, EnergyConservedToSecondOrderWithoutDamping) {
  ContactParams p;
  p.eta_n = 0.0;
  auto s0 = sj::test::random_state(64, 0.9, 3, 0.0, 0.0);
  // Start from a relaxed dense state with kinetic energy, so contacts open and close.
  Dynamics prep;
  ASSERT_TRUE(load_dynamics(prep, s0, p, 0.0, 0.05, 1, 0.2).ok());
  fire_minimize(prep, FireOptions{});
  s0 = export_state(prep);
  Rng rng(5);
  for (size_t i = 0; i < s0.size(); ++i) {
    s0.px[i] = 0.02 * (rng.uniform() - 0.5);
    s0.py[i] = 0.02 * (rng.uniform() - 0.5);
  }
  const double e0 = energy(s0, p);
  auto drift = [&](double dt) {
    Dynamics d;
    EXPECT_TRUE(load_dynamics(d, s0, p, 0.0, dt, 1, 0.2).ok());
    double worst = 0;
    for (int k = 0; k < int(20.0 / dt); ++k) {
      EXPECT_TRUE(sllod_step(d, nullptr));
      if (k % 10 == 0) worst = std::max(worst, std::abs(energy(export_state(d), p) - e0));
    }
    return worst / e0;
  };
  const double d1 = drift(0.02), d2 = drift(0.01);
  EXPECT_LT(d2, 1e-3);
  EXPECT_GT(d1 / d2, 3.0) << d1 << " " << d2;  // ~4 for a second-order scheme
}

TEST(Integrator, TotalPeculiarMomentumStaysZeroUnderShear) {
  auto s = sj::test::random_state(200, 0.86, 8, 0.37, 0.1);
  double sx = 0, sy = 0;
  for (size_t i = 0; i < s.size(); ++i) sx += s.px[i], sy += s.py[i];
  for (size_t i = 0; i < s.size(); ++i) s.px[i] -= sx / s.size(), s.py[i] -= sy / s.size();
  Dynamics d;
  ASSERT_TRUE(load_dynamics(d, s, ContactParams{}, 0.01, 0.05, 1, 0.2).ok());
  for (int k = 0; k < 2000; ++k) ASSERT_TRUE(sllod_step(d, nullptr));
  double px = 0, py = 0, pabs = 0;
  for (size_t i = 0; i < d.s.size(); ++i) px += d.s.px[i], py += d.s.py[i], pabs += std::abs(d.s.px[i]);
  EXPECT_LT(std::abs(px), 1e-12 * std::max(1.0, pabs));
  EXPECT_LT(std::abs(py), 1e-12 * std::max(1.0, pabs));
}

TEST(Integrator, NonTouchingDisksStreamWithTheFlowAndStayStillInThePeculiarFrame) {
  std::vector<double> x, y, d;
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 5; ++c) x.push_back(c * 4.0 + 1.0), y.push_back(r * 4.0 + 0.3), d.push_back(0.8);
  auto s = sj::test::make_state(20.0, x, y, d);
  Dynamics dyn;
  const double gdot = 0.02, dt = 0.05;
  ASSERT_TRUE(load_dynamics(dyn, s, ContactParams{}, gdot, dt, 1, 0.2).ok());
  const int steps = 4000;  // strain 4: every disk crosses x periodically many times
  for (int k = 0; k < steps; ++k) ASSERT_TRUE(sllod_step(dyn, nullptr));
  const SystemState end = export_state(dyn);
  const double t = steps * dt;
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(end.px[i], 0.0);
    EXPECT_EQ(end.py[i], 0.0);
    EXPECT_EQ(end.y[i], s.y[i]);
    double want = s.x[i] + gdot * s.y[i] * t;
    want -= 20.0 * std::floor(want / 20.0);
    double diff = end.x[i] - want;
    diff -= 20.0 * std::round(diff / 20.0);
    EXPECT_NEAR(diff, 0.0, 1e-9) << i;
  }
}

TEST(Integrator, TranslationAcrossBothBoundariesChangesNoStress) {
  auto s = sj::test::random_state(256, 0.86, 11, 12.9, 0.1);
  Dynamics a;
  ASSERT_TRUE(load_dynamics(a, s, ContactParams{}, 0.1, 0.05, 1, 0.2).ok());
  StepSample sa;
  refresh_forces(a, &sa);
  // Shift every disk by (3.3, 0.4 L): many cross the periodic x edge and the sheared y seam.
  LeesEdwardsBox box(s.L, s.strain);
  auto t = s;
  for (size_t i = 0; i < t.size(); ++i) {
    t.x[i] += 3.3;
    t.y[i] += 0.4 * s.L;
    box.wrap(t.x[i], t.y[i]);
  }
  Dynamics b;
  ASSERT_TRUE(load_dynamics(b, t, ContactParams{}, 0.1, 0.05, 1, 0.2).ok());
  StepSample sb;
  refresh_forces(b, &sb);
  const double scale = std::abs(sa.contacts.sxx) + std::abs(sa.contacts.syy);
  EXPECT_NEAR(sa.contacts.sxy, sb.contacts.sxy, 1e-11 * scale);
  EXPECT_NEAR(sa.contacts.sxx, sb.contacts.sxx, 1e-11 * scale);
  EXPECT_NEAR(sa.contacts.syy, sb.contacts.syy, 1e-11 * scale);
  EXPECT_EQ(sa.contacts.contacts, sb.contacts.contacts);
}

}  // namespace
