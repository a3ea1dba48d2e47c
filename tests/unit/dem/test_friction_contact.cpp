// Frictional contact law on single pairs, hand-computed: rolling without slip, sliding at the
// Coulomb cap, and the stick rule step by step (docs/friction.md "Stick rule").
#include <gtest/gtest.h>

#include "common/dem/contact_law.hpp"
#include "common/dem/evaluate_forces.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;

namespace {

ContactParams friction(double mu) {
  ContactParams p;
  p.mu = mu;
  return p;
}

// Disk 0 right of disk 1 along x: n_01 = (1, 0), t_01 = (0, 1); overlap 0.1, f_n = 0.1 at rest.
SystemState pair_along_x(double d0, double d1) {
  const double c = 0.5 * (d0 + d1);
  return sj::test::make_state(10.0, {5.0 + 0.5 * (c - 0.1), 5.0 - 0.5 * (c - 0.1)}, {5.0, 5.0}, {d0, d1});
}

TEST(FrictionContact, RollingWithoutSlipFeelsNoTangentialForce) {
  // Binary-exact numbers, so "no force" can be checked as exactly zero.
  for (auto [d0, d1] : {std::pair{1.0, 1.0}, std::pair{0.75, 1.25}}) {
    auto s = pair_along_x(d0, d1);
    // v_01 . t = 0.5; spins 0.5 give (d0 w0 + d1 w1)/2 = 0.5: the contact points move together.
    s.py = {0.375, -0.125};
    s.omega = {0.5, 0.5};
    auto rep = evaluate_forces(s, friction(0.5), 0.0, 0.05);
    ASSERT_TRUE(rep.ok()) << rep.error().to_string();
    EXPECT_NEAR(rep.value().fx[0], 0.1, 1e-15);
    EXPECT_EQ(rep.value().fy[0], 0.0);
    EXPECT_EQ(rep.value().torque[0], 0.0);
    EXPECT_EQ(rep.value().torque[1], 0.0);
    EXPECT_TRUE(rep.value().contacts_after.empty());  // u_t stays 0
  }
  // The same motion without the spins slips, so the test above can fail.
  auto s = pair_along_x(1.0, 1.0);
  s.py = {0.375, -0.125};
  EXPECT_NE(evaluate_forces(s, friction(0.5), 0.0, 0.05).value().fy[0], 0.0);
}

TEST(FrictionContact, SlidingAtConstantSlipFeelsExactlyMuFnOpposingIt) {
  const double mu = 0.4;
  for (double slip : {0.5, -0.3, 2.0}) {
    auto s = pair_along_x(1.0, 1.0);
    s.py = {0.5 * slip, -0.5 * slip};  // v_t = slip, no spin
    s.contacts = {{0, 1, 0.7 * (slip > 0 ? 1 : -1)}};  // stretched spring in the slip direction
    auto rep = evaluate_forces(s, friction(mu), 0.0, 0.05).value();
    const double fn = 0.1;  // v_n = 0
    EXPECT_NEAR(rep.fx[0], fn, 1e-15);
    EXPECT_NEAR(rep.fy[0], -std::copysign(mu * fn, slip), 1e-15) << slip;
    EXPECT_NEAR(rep.fy[1], std::copysign(mu * fn, slip), 1e-15);
    // tau = -(sigma/2) f_t on both disks.
    EXPECT_NEAR(rep.torque[0], 0.5 * std::copysign(mu * fn, slip), 1e-15);
    EXPECT_NEAR(rep.torque[1], 0.5 * std::copysign(mu * fn, slip), 1e-15);
    // Sliding: the history is frozen.
    ASSERT_EQ(rep.contacts_after.size(), 1u);
    EXPECT_EQ(rep.contacts_after[0].u_t, s.contacts[0].u_t);
  }
}

TEST(FrictionContact, StickThenSlipFollowsTheStickRuleStepByStep) {
  // k_t = 1, eta_t = 0.1, mu = 0.5, f_n = 0.1 (cap 0.05), dt = 0.1, v_t = 0.2 then reversed. The
  // trial spring is the history advanced to the force's time, u + du with du = v dt here (steady
  // slip: the trapezoid of equal velocities).
  const double k = 1.0, eta = 0.1, mu = 0.5, fn = 0.1, dt = 0.1;
  struct Step { double u, v, f_want, u_want; };
  const Step steps[] = {
      {0.00, 0.2, -0.04, 0.02},   // h = -(0.02) - 0.02 = -0.04: sticks, u advances by v dt
      {0.02, 0.2, -0.05, 0.02},   // h = -0.04 - 0.02 = -0.06: slides at the cap, u frozen
      {0.02, 0.2, -0.05, 0.02},   // still sliding, still frozen
      {0.02, -0.2, 0.02, 0.00},   // reversed: h = -0.00 + 0.02 = 0.02, sticks again, u moves back
  };
  double u = 0.0;
  for (const auto& st : steps) {
    ASSERT_NEAR(u, st.u, 1e-15);
    u = st.u;
    const auto r = tangential_force(u, st.v * dt, st.v, fn, k, eta, mu);
    EXPECT_NEAR(r.f_t, st.f_want, 1e-15) << "u=" << st.u << " v=" << st.v;
    EXPECT_NEAR(r.u_next, st.u_want, 1e-15) << "u=" << st.u << " v=" << st.v;
    u = r.u_next;
  }
  // Beyond the cap but moving back (u v < 0): h = -0.199 + 0.001, slides at the cap, yet u
  // advances.
  const auto back = tangential_force(0.2, -0.01 * dt, -0.01, fn, k, eta, mu);
  EXPECT_NEAR(back.f_t, -0.05, 1e-15);
  EXPECT_NEAR(back.u_next, 0.199, 1e-15);
  // An evaluation without a time step (du = 0) uses the history as it is and leaves it.
  const auto at_rest = tangential_force(0.03, 0.0, 0.0, fn, k, eta, mu);
  EXPECT_NEAR(at_rest.f_t, -0.03, 1e-15);
  EXPECT_EQ(at_rest.u_next, 0.03);
  // A contact without normal force cannot carry a tangential one.
  EXPECT_EQ(tangential_force(0.3, 0.1 * dt, 0.1, 0.0, k, eta, mu).f_t, 0.0);
}

TEST(FrictionContact, EvaluateForcesAppliesTheStickRuleWithoutAdvancingTheInput) {
  auto s = pair_along_x(1.0, 1.0);
  s.py = {0.05, -0.05};  // v_t = 0.1
  s.contacts = {{0, 1, 0.01}};
  auto rep = evaluate_forces(s, friction(0.5), 0.0, 0.1).value();
  // h_t = -0.01 - 0.1 = -0.11 beyond the cap 0.05: slides, u frozen at 0.01.
  EXPECT_NEAR(rep.fy[0], -0.05, 1e-15);
  EXPECT_EQ(rep.contacts_after.at(0).u_t, 0.01);
  s.py = {0.01, -0.01};  // v_t = 0.02: h = -0.03, sticks, u = 0.01 + 0.002
  rep = evaluate_forces(s, friction(0.5), 0.0, 0.1).value();
  EXPECT_NEAR(rep.fy[0], -0.03, 1e-15);
  EXPECT_NEAR(rep.contacts_after.at(0).u_t, 0.012, 1e-15);
  EXPECT_EQ(s.contacts[0].u_t, 0.01);
  // A listed pair out of contact drops its history.
  auto apart = sj::test::make_state(10.0, {6.2, 5.0}, {5.0, 5.0}, {1.0, 1.0});
  apart.contacts = {{0, 1, 0.3}};
  EXPECT_TRUE(evaluate_forces(apart, friction(0.5), 0.0, 0.1).value().contacts_after.empty());
}

TEST(FrictionContact, BadFrictionInputIsRejectedNamingTheField) {
  auto s = pair_along_x(1.0, 1.0);
  auto bad = evaluate_forces(s, friction(-0.1), 0.0, 0.1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().field, "mu");
  s.contacts = {{1, 0, 0.1}};
  bad = evaluate_forces(s, friction(0.5), 0.0, 0.1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().field, "contact_pair");
  s.contacts.clear();
  s.omega[1] = NAN;
  EXPECT_FALSE(evaluate_forces(s, friction(0.5), 0.0, 0.1).ok());
}

}  // namespace
