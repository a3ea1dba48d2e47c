// Frictional dynamics: no energy injected by friction, angular momentum in a free collision,
// history through list rebuilds, seam crossings and checkpoints (docs/friction.md).
#include <gtest/gtest.h>

#include <cmath>

#include "common/dem/dynamics.hpp"
#include "common/dem/prepare.hpp"
#include "common/dem/run.hpp"
#include "tests/support/run_compare.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;
using sj::test::mechanical_energy;

namespace {

ContactParams frictional(double mu, double eta) {
  ContactParams p;
  p.mu = mu;
  p.eta_n = eta;
  p.eta_t = eta;
  return p;
}

// Oblique collision of two spinning disks far from the boundaries.
SystemState oblique_pair() {
  auto s = sj::test::make_state(20.0, {9.0, 9.95}, {10.25, 10.0}, {1.0, 0.8});
  s.px = {0.5, -0.5};
  s.py = {-0.05, 0.05};
  s.omega = {0.8, -0.3};
  return s;
}

TEST(FrictionDynamics, MechanicalEnergyOnlyDecreasesInADampedFrictionalCollision) {
  for (double mu : {0.2, 1.0}) {
    const ContactParams p = frictional(mu, 0.3);
    Dynamics d;
    ASSERT_TRUE(load_dynamics(d, oblique_pair(), p, 0.0, 1e-3, 1, 0.2).ok());
    double previous = mechanical_energy(export_state(d), p);
    const double e0 = previous;
    bool touched = false, slid = false;  // contact formed; tangential force acted
    for (int k = 0; k < 4000; ++k) {
      ASSERT_TRUE(sllod_step(d, nullptr));
      const SystemState now = export_state(d);
      if (!now.contacts.empty()) touched = true;
      if (d.f.torque[0] != 0.0) slid = true;  // a tangential force acted
      const double e = mechanical_energy(now, p);
      ASSERT_LE(e, previous + 1e-12 * e0) << "step " << k << " mu " << mu;
      previous = e;
    }
    EXPECT_TRUE(touched);
    EXPECT_TRUE(slid);
    EXPECT_LT(previous, 0.9 * e0);
  }
}

double angular_momentum(const SystemState& s, double* spin = nullptr) {
  double orbital = 0, own = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    orbital += s.x[i] * s.py[i] - s.y[i] * s.px[i];
    own += (s.diameter[i] * s.diameter[i] / 8.0) * s.omega[i];
  }
  if (spin) *spin = own;
  return orbital + own;
}

TEST(FrictionDynamics, AngularMomentumIsConservedInAFreeFrictionalCollision) {
  for (double eta : {0.0, 0.5}) {
    const ContactParams p = frictional(0.5, eta);
    Dynamics d;
    const SystemState s0 = oblique_pair();
    ASSERT_TRUE(load_dynamics(d, s0, p, 0.0, 1e-3, 1, 0.2).ok());
    double spin0 = 0, spin1 = 0;
    const double l0 = angular_momentum(s0, &spin0);
    double max_overlap = 0;
    for (int k = 0; k < 4000; ++k) {
      ASSERT_TRUE(sllod_step(d, nullptr));
      const SystemState now = export_state(d);
      const double dx = now.x[0] - now.x[1], dy = now.y[0] - now.y[1];
      max_overlap = std::max(max_overlap, 0.9 - std::sqrt(dx * dx + dy * dy));
    }
    const SystemState end = export_state(d);
    const double l1 = angular_momentum(end, &spin1);
    const double exchanged = std::abs(spin1 - spin0);
    ASSERT_GT(exchanged, 1e-3);  // friction really moved angular momentum between orbit and spin
    // model.md's lever arm sigma_i/2 (not |r_ij|/2) leaves a residual of order delta/sigma_ij
    // of the exchanged part (docs/friction.md); a sign error would leave twice the exchange.
    EXPECT_LT(std::abs(l1 - l0), 2.0 * (max_overlap / 0.9) * exchanged + 1e-12)
        << "eta " << eta << " exchanged " << exchanged << " overlap " << max_overlap;
  }
}

SystemState sheared_dense(int n, double phi, uint64_t seed) {
  auto s = sj::test::random_state(n, phi, seed, 0.3, 0.0);
  Dynamics prep;
  EXPECT_TRUE(load_dynamics(prep, s, ContactParams{}, 0.0, 0.05, 1, 0.2).ok());
  fire_minimize(prep, FireOptions{});
  return export_state(prep);
}

TEST(FrictionDynamics, HistorySurvivesAForcedListRebuildBitwise) {
  const ContactParams p = frictional(0.4, 1.0);
  const SystemState s = sheared_dense(256, 0.87, 2);
  Dynamics a, b;
  ASSERT_TRUE(load_dynamics(a, s, p, 0.05, 0.05, 1, 0.2).ok());
  ASSERT_TRUE(load_dynamics(b, s, p, 0.05, 0.05, 1, 0.2).ok());
  for (int k = 0; k < 400; ++k) {
    if (k % 2 == 0) b.list.drift_bound = b.list.skin;  // forces a rebuild in b's next step
    ASSERT_TRUE(sllod_step(a, nullptr));
    ASSERT_TRUE(sllod_step(b, nullptr));
  }
  EXPECT_GT(b.list.builds, a.list.builds + 100);
  const SystemState ea = export_state(a), eb = export_state(b);
  ASSERT_GT(ea.contacts.size(), 100u);
  ASSERT_EQ(ea.contacts.size(), eb.contacts.size());
  for (size_t k = 0; k < ea.contacts.size(); ++k) {
    EXPECT_EQ(ea.contacts[k].i, eb.contacts[k].i);
    EXPECT_EQ(ea.contacts[k].j, eb.contacts[k].j);
    EXPECT_EQ(ea.contacts[k].u_t, eb.contacts[k].u_t);
  }
  EXPECT_EQ(ea.x, eb.x);
  EXPECT_EQ(ea.omega, eb.omega);
}

TEST(FrictionDynamics, HistoryIsUnchangedByCrossingTheBoundaries) {
  // The same sheared system, once as is and once translated by (3.3, 0.4 L): in the copy many
  // contacts straddle the sheared seam and the x edge, and disks cross them during the run.
  const ContactParams p = frictional(0.4, 1.0);
  const SystemState s = sheared_dense(256, 0.87, 4);
  LeesEdwardsBox box(s.L, s.strain);
  SystemState t = s;
  for (size_t i = 0; i < t.size(); ++i) {
    t.x[i] += 3.3;
    t.y[i] += 0.4 * s.L;
    box.wrap(t.x[i], t.y[i]);
  }
  Dynamics a, b;
  ASSERT_TRUE(load_dynamics(a, s, p, 0.05, 0.05, 1, 0.2).ok());
  ASSERT_TRUE(load_dynamics(b, t, p, 0.05, 0.05, 1, 0.2).ok());
  for (int k = 0; k < 300; ++k) {
    ASSERT_TRUE(sllod_step(a, nullptr));
    ASSERT_TRUE(sllod_step(b, nullptr));
  }
  const SystemState ea = export_state(a), eb = export_state(b);
  ASSERT_GT(ea.contacts.size(), 100u);
  ASSERT_EQ(ea.contacts.size(), eb.contacts.size());
  double scale = 0;
  for (const auto& c : ea.contacts) scale = std::max(scale, std::abs(c.u_t));
  for (size_t k = 0; k < ea.contacts.size(); ++k) {
    ASSERT_EQ(ea.contacts[k].i, eb.contacts[k].i);
    ASSERT_EQ(ea.contacts[k].j, eb.contacts[k].j);
    EXPECT_NEAR(ea.contacts[k].u_t, eb.contacts[k].u_t, 1e-9 * scale) << k;
  }
  for (size_t i = 0; i < s.size(); ++i) EXPECT_NEAR(ea.omega[i], eb.omega[i], 1e-9) << i;
}

RunConfig frictional_job() {
  RunConfig c;
  c.N = 64;
  c.phi = 0.86;
  c.gamma_dot = 1e-2;
  c.seed = 3;
  c.contact.mu = 0.4;
  c.dt = 0.025;  // the frictional default (spin modes of sticking contacts, stability.hpp)
  c.strain_transient = 0.05;
  c.strain_measure = 0.2;
  c.series_blocks = 20;
  return c;
}

using sj::test::expect_same_outcome;

TEST(FrictionRun, ResumingFromAMidRunCheckpointEndsBitwiseEqual) {
  const auto c = frictional_job();
  sj::test::CheckpointCapture checkpoint(9);
  const auto full = run_simulation(c, checkpoint.hooks());
  ASSERT_EQ(full.status, RunOutcome::Status::kDone) << full.error;
  ASSERT_TRUE(checkpoint.state.has_value());
  ASSERT_FALSE(checkpoint.state->contacts.empty());  // the checkpoint really carries history
  auto resumed_cfg = checkpoint.resume_config(c);
  const auto resumed = run_simulation(resumed_cfg);
  ASSERT_EQ(resumed.status, RunOutcome::Status::kDone) << resumed.error;
  expect_same_outcome(full, resumed);
  // Dropping the history from the checkpoint changes the continuation: it is really used.
  resumed_cfg.init->contacts.clear();
  EXPECT_NE(run_simulation(resumed_cfg).final_state.x, full.final_state.x);
  EXPECT_GT(full.summary.S.mean, 0);
}

TEST(FrictionRun, ThreadCountDoesNotChangeTheResult) {
  auto c = frictional_job();
  // 600 disks: three row chunks, so the threaded path really splits work. A short FIRE start
  // instead of the full preparation keeps the test fast (overlaps are already small).
  auto s = sj::test::random_state(600, 0.84, 7, 0.0, 0.0);
  Dynamics prep;
  ASSERT_TRUE(load_dynamics(prep, s, ContactParams{}, 0.0, 0.05, 1, 0.2).ok());
  FireOptions quick;
  quick.max_iterations = 300;
  fire_minimize(prep, quick);
  c.init = export_state(prep);
  c.strain_measure = 0.02;
  c.strain_transient = 0.0;
  c.gamma_dot = 0.02;
  const auto one = run_simulation(c);
  c.threads = 2;
  c.exact_threads = true;  // below the size where the engine would choose 2 threads itself
  const auto two = run_simulation(c);
  ASSERT_EQ(one.status, RunOutcome::Status::kDone) << one.error;
  expect_same_outcome(one, two);
}

}  // namespace
