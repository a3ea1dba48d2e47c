// Two-disk head-on collision against the damped oscillator with the no-attraction cut: the
// contact force ends when k delta + eta d(delta)/dt reaches 0, not when the overlap does.
#include <gtest/gtest.h>

#include <cmath>

#include "common/dem/dynamics.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;

namespace {

struct Analytic {
  double t_contact;    // duration of non-zero force
  double restitution;  // |relative velocity after| / |before|
};

// Relative coordinate of two unit masses: m_eff = 1/2, delta'' + 2a delta' + 2k delta = 0 with
// a = eta (= eta / (2 m_eff)), delta(0) = 0, delta'(0) = v0. Force k delta + eta delta' = 0 at
// omega t = pi - atan2(eta omega, k - eta a).
Analytic analytic(double k, double eta) {
  const double a = eta, w = std::sqrt(2 * k - eta * eta);
  const double theta = M_PI - std::atan2(eta * w, k - eta * a);
  const double t = theta / w;
  const double e = std::exp(-a * t) * (a * std::sin(theta) - w * std::cos(theta)) / w;
  return {t, e};
}

struct Measured {
  double t_force = 0, restitution = 0, overlap_at_release = -1;
  bool attracted = false;
};

Measured collide(double k, double eta, double dt) {
  auto s = sj::test::make_state(20.0, {9.0, 10.5}, {10.0, 10.0}, {1.0, 1.0});
  const double v0 = 1.0;
  s.px = {0.5 * v0, -0.5 * v0};
  ContactParams p;
  p.k_n = k;
  p.eta_n = eta;
  Dynamics d;
  EXPECT_TRUE(load_dynamics(d, s, p, 0.0, dt, 1, 0.2).ok());
  Measured m;
  bool was_on = false, released = false;
  for (int step = 0; step < int(20.0 / dt); ++step) {
    EXPECT_TRUE(sllod_step(d, nullptr));
    const int64_t left = d.id[0] == 0 ? 0 : 1;  // storage slot of disk 0
    const double f_left = d.f.fx[left];
    if (f_left > 0) m.attracted = true;  // a pull on the left disk towards the right one
    const bool on = f_left < 0;
    if (on) m.t_force += dt;
    if (was_on && !on && !released) {
      released = true;
      const SystemState now = export_state(d);
      m.overlap_at_release = 1.0 - std::abs(now.x[1] - now.x[0]);
    }
    was_on = on;
  }
  const SystemState end = export_state(d);
  m.restitution = std::abs(end.px[1] - end.px[0]) / v0;
  return m;
}

class HeadOn : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(HeadOn, RestitutionAndDurationMatchTheDampedOscillator) {
  const auto [k, eta] = GetParam();
  const Analytic want = analytic(k, eta);
  const double dt = 1e-3;
  const Measured got = collide(k, eta, dt);
  EXPECT_NEAR(got.t_force, want.t_contact, 2.5 * dt);
  EXPECT_NEAR(got.restitution, want.restitution, 3e-3 * want.restitution + 1e-4);
  EXPECT_FALSE(got.attracted);
  // With damping the force is cut while the disks still overlap.
  EXPECT_GT(got.overlap_at_release, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Constants, HeadOn,
                         ::testing::Values(std::make_pair(1.0, 1.0), std::make_pair(1.0, 0.3),
                                           std::make_pair(2.0, 0.5)));

TEST(HeadOn, PaperConstantsGiveExpMinusHalfPi) {
  // k = eta = 1: omega = 1 and the force ends at t = pi/2 with e = exp(-pi/2) ~ 0.208.
  const Analytic a = analytic(1.0, 1.0);
  EXPECT_NEAR(a.t_contact, M_PI / 2, 1e-12);
  EXPECT_NEAR(a.restitution, std::exp(-M_PI / 2), 1e-12);
}

TEST(HeadOn, ErrorShrinksWithTheStep) {
  const Analytic want = analytic(1.0, 0.3);
  const double e1 = std::abs(collide(1.0, 0.3, 4e-3).restitution - want.restitution);
  const double e2 = std::abs(collide(1.0, 0.3, 1e-3).restitution - want.restitution);
  EXPECT_LT(e2, e1);
}

}  // namespace
