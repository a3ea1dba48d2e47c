// Frictional forces, torques and stress with history against the brute-force reference, and the
// threaded frictional path against the serial one, bitwise.
#include <gtest/gtest.h>

#include "common/dem/dynamics.hpp"
#include "common/dem/evaluate_forces.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;

namespace {

using sj::test::frictional_state;

struct Case {
  int n;
  double phi, strain;
};

class FrictionVsBruteForce : public ::testing::TestWithParam<Case> {};

TEST_P(FrictionVsBruteForce, ForcesTorquesAndStressAgree) {
  const Case c = GetParam();
  ContactParams p;
  p.eta_n = 0.7;
  p.k_t = 0.8;
  p.eta_t = 0.6;
  p.mu = 0.3;  // low enough that both sticking and sliding contacts occur
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const SystemState s = frictional_state(c.n, c.phi, seed, c.strain);
    ASSERT_FALSE(s.contacts.empty());
    const double gdot = 0.3;
    auto rep = evaluate_forces(s, p, gdot, 0.05);
    ASSERT_TRUE(rep.ok()) << rep.error().to_string();
    const auto ref = sj::test::brute_force(s, p, gdot);
    double fscale = 0, tscale = 0;
    for (int i = 0; i < c.n; ++i) {
      fscale = std::max(fscale, std::abs(ref.fx[i]) + std::abs(ref.fy[i]));
      tscale = std::max(tscale, std::abs(ref.torque[i]));
    }
    ASSERT_GT(tscale, 0.0);
    for (int i = 0; i < c.n; ++i) {
      ASSERT_NEAR(rep.value().fx[i], ref.fx[i], 1e-12 * fscale) << "disk " << i;
      ASSERT_NEAR(rep.value().fy[i], ref.fy[i], 1e-12 * fscale) << "disk " << i;
      ASSERT_NEAR(rep.value().torque[i], ref.torque[i], 1e-12 * tscale) << "disk " << i;
    }
    const double sscale = std::abs(ref.sxx) + std::abs(ref.syy);
    EXPECT_NEAR(rep.value().sxx, ref.sxx, 1e-12 * sscale);
    EXPECT_NEAR(rep.value().sxy, ref.sxy, 1e-12 * sscale);
    EXPECT_NEAR(rep.value().syx, ref.syx, 1e-12 * sscale);
    EXPECT_NEAR(rep.value().syy, ref.syy, 1e-12 * sscale);
    // Tangential forces make the virial asymmetric; a reference without them would agree on none.
    EXPECT_GT(std::abs(ref.sxy - ref.syx), 1e-6 * sscale);
  }
}

INSTANTIATE_TEST_SUITE_P(Boxes, FrictionVsBruteForce,
                         ::testing::Values(Case{16, 0.85, 0.37}, Case{64, 0.86, 12.9},
                                           Case{256, 0.88, 0.0}, Case{256, 0.88, 0.37}));

TEST(FrictionForces, TotalForceVanishesAndTheFrictionlessPathIgnoresHistory) {
  SystemState s = frictional_state(256, 0.88, 9, 12.9);
  ContactParams p;
  p.mu = 0.5;
  auto rep = evaluate_forces(s, p, 0.1, 0.05).value();
  double sx = 0, sy = 0, scale = 0;
  for (size_t i = 0; i < s.size(); ++i)
    sx += rep.fx[i], sy += rep.fy[i], scale += std::abs(rep.fx[i]);
  EXPECT_LT(std::abs(sx), 1e-13 * scale);
  EXPECT_LT(std::abs(sy), 1e-13 * scale);
  // mu = 0: spins and history are ignored, no torque, no history out.
  auto plain = evaluate_forces(s, ContactParams{}, 0.1, 0.05).value();
  s.contacts.clear();
  std::fill(s.omega.begin(), s.omega.end(), 0.0);
  auto bare = evaluate_forces(s, ContactParams{}, 0.1, 0.05).value();
  EXPECT_EQ(plain.fx, bare.fx);
  EXPECT_TRUE(plain.contacts_after.empty());
  for (double t : plain.torque) EXPECT_EQ(t, 0.0);
}

TEST(FrictionForces, ThreadedPathIsBitwiseTheSerialPath) {
  SystemState s = frictional_state(1200, 0.86, 5, 0.37);
  ContactParams p;
  p.mu = 0.3;
  Dynamics serial, threaded;
  ASSERT_TRUE(load_dynamics(serial, s, p, 0.2, 0.05, 1, 0.2).ok());
  ASSERT_TRUE(load_dynamics(threaded, s, p, 0.2, 0.05, 2, 0.2).ok());
  StepSample a, b;
  refresh_forces(serial, &a);
  refresh_forces(threaded, &b);
  EXPECT_EQ(serial.f.fx, threaded.f.fx);
  EXPECT_EQ(serial.f.fy, threaded.f.fy);
  EXPECT_EQ(serial.f.torque, threaded.f.torque);
  EXPECT_EQ(serial.ut_next, threaded.ut_next);
  EXPECT_EQ(a.contacts.sxy, b.contacts.sxy);
  EXPECT_EQ(a.contacts.syx, b.contacts.syx);
  for (int k = 0; k < 50; ++k) {
    ASSERT_TRUE(sllod_step(serial, nullptr));
    ASSERT_TRUE(sllod_step(threaded, nullptr));
  }
  const auto sa = export_state(serial), sb = export_state(threaded);
  EXPECT_EQ(sa.x, sb.x);
  EXPECT_EQ(sa.omega, sb.omega);
  ASSERT_EQ(sa.contacts.size(), sb.contacts.size());
  for (size_t k = 0; k < sa.contacts.size(); ++k) EXPECT_EQ(sa.contacts[k].u_t, sb.contacts[k].u_t);
}

}  // namespace
