// Quasi-static shear: unjammed and jammed state points, agreement with slow SLLOD, FIRE option,
// resumption, and loud failure of a relaxation that cannot converge (docs/quasi_static.md).
#include <gtest/gtest.h>

#include <cmath>

#include "common/dem/run.hpp"
#include "tests/support/run_compare.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;

namespace {

RunConfig qs_job(double phi) {
  RunConfig c;
  c.method = Method::kQuasiStatic;
  c.N = 64;
  c.phi = phi;
  c.seed = 11;
  c.qs.dgamma = 1e-3;
  c.qs.e_th = 1e-7;
  c.strain_transient = 0.1;
  c.strain_measure = 0.2;
  c.series_blocks = 10;
  return c;
}

// Every relaxed state of the run is in force balance and at rest (the definition of QS).
void expect_relaxed(const RunOutcome& out, const RunConfig& c) {
  ASSERT_TRUE(out.summary.relaxation.has_value());
  EXPECT_LT(out.summary.relaxation->residual_max, c.qs.f_tol);
  for (const auto& row : out.series) {
    EXPECT_LT(row.residual_force, c.qs.f_tol);
    EXPECT_EQ(row.kinetic_energy, 0.0);  // sampled at rest
  }
}

TEST(QuasiStatic, BelowJammingTheRelaxedStressVanishesAndNothingIsJammed) {
  // Far below phi_J a relaxed state has no load-bearing contacts: S and P vanish to the force
  // tolerance, even with a coarse dgamma = 1e-3 (a kinetic-energy criterion alone left S ~ 1e-6).
  auto c = qs_job(0.80);
  c.strain_transient = 0.02;
  c.strain_measure = 0.05;
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  ASSERT_TRUE(out.summary.jammed_fraction.has_value());
  EXPECT_EQ(*out.summary.jammed_fraction, 0.0);
  EXPECT_EQ(out.summary.jammed_samples, 10);
  EXPECT_LT(std::abs(out.summary.S.mean), 1e-10);
  EXPECT_LT(out.summary.P.mean, 1e-9);
  EXPECT_EQ(out.summary.z_nr.mean, 0.0);  // nothing bears load
  expect_relaxed(out, c);
}

TEST(QuasiStatic, TheForceCriterionNotTheKineticOneEndsARelaxation) {
  // After a small affine step the kinetic energy starts far below e_th, so a kinetic criterion
  // stops at once; the force tolerance makes the relaxation run until the state is balanced.
  auto c = qs_job(0.80);
  c.qs.dgamma = 1e-4;
  c.strain_transient = 0.005;
  c.strain_measure = 0.01;
  const auto strict = run_simulation(c);
  ASSERT_EQ(strict.status, RunOutcome::Status::kDone) << strict.error;
  expect_relaxed(strict, c);
  EXPECT_GT(strict.summary.relaxation->steps_mean, 50.0);
  auto loose = c;
  loose.qs.f_tol = 1e-3;
  const auto early = run_simulation(loose);
  ASSERT_EQ(early.status, RunOutcome::Status::kDone) << early.error;
  EXPECT_LT(early.summary.relaxation->steps_mean, 0.5 * strict.summary.relaxation->steps_mean);
  EXPECT_GT(early.summary.relaxation->residual_max, 10 * c.qs.f_tol);
  EXPECT_GT(std::abs(early.summary.S.mean), 100 * std::abs(strict.summary.S.mean));
}

TEST(QuasiStatic, AStateWithoutContactsIsRelaxedAtOnce) {
  // A 4 x 4 square lattice of unit disks 2.5 apart: the affine steps never bring two into
  // contact, no disk feels a force, and no MD step is needed (it used to fail after
  // max_relax_steps because its kinetic energy, zero, never decreased).
  std::vector<double> x, y;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) {
      x.push_back(1.25 + 2.5 * k);
      y.push_back(1.25 + 2.5 * r);
    }
  auto c = qs_job(0.0);
  c.init = sj::test::make_state(10.0, x, y, std::vector<double>(16, 1.0));
  c.qs.dgamma = 1e-4;
  c.strain_transient = 0.0;
  c.strain_measure = 0.01;
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  EXPECT_EQ(out.summary.steps, 0);
  EXPECT_EQ(out.summary.relaxation->steps_max, 0);
  EXPECT_EQ(out.summary.S.mean, 0.0);
  EXPECT_EQ(*out.summary.jammed_fraction, 0.0);
  expect_relaxed(out, c);
}

TEST(QuasiStatic, DiluteSystemsRunAndCarryNoStress) {
  // phi = 0.3: FIRE leaves pairs just touching, which the shear presses together now and then;
  // each such relaxation is short, and the relaxed states carry no stress.
  auto c = qs_job(0.30);
  c.qs.dgamma = 1e-4;
  c.strain_transient = 0.0;
  c.strain_measure = 0.01;
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  EXPECT_EQ(*out.summary.jammed_fraction, 0.0);
  EXPECT_LT(std::abs(out.summary.S.mean), 1e-10);
  expect_relaxed(out, c);
}

TEST(QuasiStatic, WellAboveJammingThereIsAYieldStressAndARigidNetwork) {
  // Small QS systems load elastically and drop in avalanches, so S fluctuates strongly: a long
  // window at phi = 0.90 resolves its mean.
  auto c = qs_job(0.90);
  c.N = 128;
  c.strain_measure = 0.4;
  c.series_blocks = 20;
  c.qs.relax = Relaxation::kFire;  // FIRE agrees with damped (below) at a fraction of the cost
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  EXPECT_GE(*out.summary.jammed_fraction, 0.8);
  EXPECT_GT(out.summary.S.mean, 1e-3);
  EXPECT_GT(out.summary.S.mean, 3 * out.summary.S.err);
  EXPECT_GT(out.summary.P.mean, 1e-2);
  // A jammed frictionless packing is at least isostatic once rattlers are removed (z_nr >= 2d).
  EXPECT_GE(out.summary.z_nr.mean, 4.0);
  EXPECT_GE(out.summary.z_nr.mean, out.summary.z.mean);
  expect_relaxed(out, c);
}

TEST(QuasiStatic, StressAgreesWithSlowSllodAboveJamming) {
  auto qs = qs_job(0.88);
  qs.N = 128;
  qs.strain_transient = 0.2;
  qs.strain_measure = 0.4;
  qs.series_blocks = 20;
  qs.qs.relax = Relaxation::kFire;
  RunConfig sl = qs;
  sl.method = Method::kSllod;
  sl.gamma_dot = 1e-4;
  const auto a = run_simulation(qs);
  const auto b = run_simulation(sl);
  ASSERT_EQ(a.status, RunOutcome::Status::kDone) << a.error;
  ASSERT_EQ(b.status, RunOutcome::Status::kDone) << b.error;
  // 3 combined sigma plus 10% of S: at N = 128 the SL stress at gamma_dot = 1e-4 still differs
  // from its limit by a few per cent, and QS with dgamma = 1e-3 by about as much
  // (docs/quasi_static.md table).
  const double tol = 3.0 * std::hypot(a.summary.S.err, b.summary.S.err) + 0.1 * a.summary.S.mean;
  EXPECT_NEAR(a.summary.S.mean, b.summary.S.mean, tol)
      << "QS " << a.summary.S.mean << " +- " << a.summary.S.err << ", SL " << b.summary.S.mean << " +- "
      << b.summary.S.err;
  const double tolP = 3.0 * std::hypot(a.summary.P.err, b.summary.P.err) + 0.1 * a.summary.P.mean;
  EXPECT_NEAR(a.summary.P.mean, b.summary.P.mean, tolP);
}

TEST(QuasiStatic, FireRelaxationIsChosenExplicitlyAndAgrees) {
  auto damped = qs_job(0.88);
  damped.strain_transient = 0.05;
  damped.strain_measure = 0.15;
  auto fire = damped;
  fire.qs.relax = Relaxation::kFire;
  const auto a = run_simulation(damped);
  const auto b = run_simulation(fire);
  ASSERT_EQ(a.status, RunOutcome::Status::kDone) << a.error;
  ASSERT_EQ(b.status, RunOutcome::Status::kDone) << b.error;
  expect_relaxed(b, fire);
  // FIRE reaches the same balance in fewer MD steps; both sample force-balanced states of the
  // same packing, which may differ in which minimum they reach after an avalanche.
  EXPECT_LT(b.summary.steps, a.summary.steps);
  const double tol = 3.0 * std::hypot(a.summary.S.err, b.summary.S.err) + 0.1 * a.summary.S.mean;
  EXPECT_NEAR(a.summary.S.mean, b.summary.S.mean, tol);
}

TEST(QuasiStatic, ResumingFromAMidRunCheckpointEndsBitwiseEqual) {
  for (double mu : {0.0, 0.5}) {
    auto c = qs_job(0.86);
    c.contact.mu = mu;
    c.dt = mu > 0 ? 0.025 : 0.05;
    c.qs.relax = Relaxation::kFire;  // the cheaper relaxation; the resume path is the same
    sj::test::CheckpointCapture checkpoint(7);
    const auto full = run_simulation(c, checkpoint.hooks());
    ASSERT_EQ(full.status, RunOutcome::Status::kDone) << full.error;
    ASSERT_TRUE(checkpoint.state.has_value());
    if (mu > 0) {
      ASSERT_FALSE(checkpoint.state->contacts.empty());
    }
    const auto resumed = run_simulation(checkpoint.resume_config(c));
    ASSERT_EQ(resumed.status, RunOutcome::Status::kDone) << resumed.error;
    sj::test::expect_same_outcome(full, resumed);
    EXPECT_EQ(full.summary.steps, resumed.summary.steps);
  }
}

TEST(QuasiStatic, ARelaxationThatCannotConvergeFailsLoudly) {
  auto c = qs_job(0.87);
  c.qs.max_relax_steps = 3;
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kFailed);
  EXPECT_NE(out.error.find("relaxation did not reach mechanical equilibrium"), std::string::npos)
      << out.error;
  EXPECT_NE(out.error.find("largest force"), std::string::npos) << out.error;
  c = qs_job(0.87);
  c.qs.f_tol = 0;
  EXPECT_NE(run_simulation(c).error.find("qs.f_tol"), std::string::npos);
  c = qs_job(0.87);
  c.qs.dgamma = 0;
  EXPECT_NE(run_simulation(c).error.find("qs.dgamma"), std::string::npos);
  c = qs_job(0.87);
  c.qs.e_th = -1;
  EXPECT_NE(run_simulation(c).error.find("qs.e_th"), std::string::npos);
}

}  // namespace
