// Quasi-static shear: unjammed and jammed state points, agreement with slow SLLOD, FIRE option,
// resumption, and loud failure of a relaxation that cannot converge (docs/quasi_static.md).
#include <gtest/gtest.h>

#include <cmath>

#include "common/dem/run.hpp"
#include "tests/support/run_compare.hpp"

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

TEST(QuasiStatic, BelowJammingTheRelaxedStressVanishesAndNothingIsJammed) {
  // dgamma = 1e-5: with e_th = 1e-7 a step of 1e-3 leaves residual stresses above s_th even below
  // jamming (docs/quasi_static.md, speed/accuracy table).
  auto c = qs_job(0.80);
  c.qs.dgamma = 1e-5;
  c.strain_transient = 0.02;
  c.strain_measure = 0.05;
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  ASSERT_TRUE(out.summary.jammed_fraction.has_value());
  EXPECT_EQ(*out.summary.jammed_fraction, 0.0);
  EXPECT_EQ(out.summary.jammed_samples, 10);
  EXPECT_LT(std::abs(out.summary.S.mean), 1e-6);
  EXPECT_LT(out.summary.P.mean, 1e-5);
  EXPECT_GE(out.summary.steps, 7000);  // one relaxation per affine step at least
}

TEST(QuasiStatic, WellAboveJammingThereIsAYieldStressAndEverythingIsJammed) {
  const auto out = run_simulation(qs_job(0.87));
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  EXPECT_EQ(*out.summary.jammed_fraction, 1.0);
  EXPECT_GT(out.summary.S.mean, 1e-3);
  EXPECT_GT(out.summary.P.mean, 1e-2);
  for (const auto& row : out.series) EXPECT_LT(row.kinetic_energy / 64.0, 1e-7);  // relaxed states
}

TEST(QuasiStatic, StressAgreesWithSlowSllodAboveJamming) {
  auto qs = qs_job(0.88);
  qs.N = 128;
  qs.strain_transient = 0.2;
  qs.strain_measure = 0.4;
  qs.series_blocks = 20;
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
  auto damped = qs_job(0.87);
  auto fire = damped;
  fire.qs.relax = Relaxation::kFire;
  const auto a = run_simulation(damped);
  const auto b = run_simulation(fire);
  ASSERT_EQ(b.status, RunOutcome::Status::kDone) << b.error;
  EXPECT_NE(a.summary.steps, b.summary.steps);  // a different relaxation really ran
  EXPECT_EQ(*b.summary.jammed_fraction, 1.0);
  EXPECT_NEAR(a.summary.S.mean, b.summary.S.mean, 0.3 * a.summary.S.mean);
}

TEST(QuasiStatic, ResumingFromAMidRunCheckpointEndsBitwiseEqual) {
  for (double mu : {0.0, 0.5}) {
    auto c = qs_job(0.86);
    c.contact.mu = mu;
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
  EXPECT_NE(out.error.find("relaxation did not reach"), std::string::npos) << out.error;
  c = qs_job(0.87);
  c.qs.dgamma = 0;
  EXPECT_NE(run_simulation(c).error.find("qs.dgamma"), std::string::npos);
  c = qs_job(0.87);
  c.qs.e_th = -1;
  EXPECT_NE(run_simulation(c).error.find("qs.e_th"), std::string::npos);
}

}  // namespace
