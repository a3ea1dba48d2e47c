// Stopping at a requested error (issue 9 item 3): with target_rel_error a run measures block by
// block until the blocking error of S, relative to S, reaches the target on a plateau (at least
// kMinTargetBlocks measured blocks), and reports target_reached and the strain it measured;
// strain_measure is then the most it measures. SL and QS; resumption ends bitwise equal.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "common/dem/block_average.hpp"
#include "common/dem/run.hpp"
#include "tests/support/run_compare.hpp"

using namespace sj::dem;

namespace {

RunConfig sl_job(double target) {
  RunConfig c;
  // Inertial flow: S's relative blocking error is ~5% after a few dozen blocks of strain 1/16.
  c.N = 256;
  c.phi = 0.5;
  c.gamma_dot = 0.1;
  c.seed = 3;
  c.strain_transient = 1.0;
  c.strain_measure = 8.0;
  c.series_blocks = 128;  // 13 steps per block
  c.target_rel_error = target;
  return c;
}

RunConfig qs_job(double target) {
  RunConfig c;
  c.method = Method::kQuasiStatic;
  // Small QS systems drop stress in avalanches: S of the relaxed states fluctuates by its own
  // size, so a 35% target takes some 45 blocks of two coarse steps each (dgamma = 0.01).
  c.N = 32;
  c.phi = 0.9;
  c.seed = 3;
  c.qs.dgamma = 1e-2;
  c.qs.f_tol = 1e-5;  // loose balance: this tests the stopping rule, not the QS stress
  c.qs.e_th = 1e-5;
  c.strain_transient = 0.04;
  c.strain_measure = 2.0;
  c.series_blocks = 100;
  c.target_rel_error = target;
  return c;
}

// The stop's own criterion, recomputed from the series the run returned.
Estimate measured_S(const RunOutcome& out, const RunConfig& c) {
  const double block = c.strain_measure / c.series_blocks;
  const size_t transient = size_t(std::ceil(c.strain_transient / block - 1e-9));
  std::vector<double> S;
  for (size_t k = transient; k < out.series.size(); ++k) S.push_back(out.series[k].S);
  return blocking_estimate(S);
}

void expect_stopped_at_target(const RunOutcome& out, const RunConfig& c) {
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  ASSERT_TRUE(out.summary.target_reached.has_value());
  EXPECT_TRUE(*out.summary.target_reached);
  const double block = c.strain_measure / c.series_blocks;
  EXPECT_LT(out.summary.strain_measured, c.strain_measure - 0.5 * block);
  EXPECT_GE(out.summary.S.samples, kMinTargetBlocks);
  EXPECT_NEAR(out.summary.strain_measured, double(out.summary.S.samples) * block, 1e-9);
  EXPECT_TRUE(out.summary.S.err_reliable);
  EXPECT_LE(out.summary.S.err, *c.target_rel_error * std::abs(out.summary.S.mean));
  const Estimate e = measured_S(out, c);
  EXPECT_EQ(e.mean, out.summary.S.mean);
  EXPECT_EQ(e.err, out.summary.S.err);
  // It stopped at the first block that met the target, not later.
  std::vector<double> S;
  const size_t transient = out.series.size() - size_t(out.summary.S.samples);
  for (size_t k = transient; k + 1 < out.series.size(); ++k) S.push_back(out.series[k].S);
  if (int64_t(S.size()) >= kMinTargetBlocks) {
    const Estimate before = blocking_estimate(S);
    EXPECT_FALSE(before.err_reliable && before.err <= *c.target_rel_error * std::abs(before.mean));
  }
  std::printf("stopped after %lld blocks (strain %.4g of %.4g): S = %.5g +/- %.3g\n",
              (long long)out.summary.S.samples, out.summary.strain_measured, c.strain_measure,
              out.summary.S.mean, out.summary.S.err);
}

TEST(TargetError, SllodStopsEarlyOnceAGenerousTargetIsMet) {
  const auto c = sl_job(0.045);
  expect_stopped_at_target(run_simulation(c), c);
}

TEST(TargetError, AnImpossibleTargetMeasuresAllOfStrainMeasure) {
  auto c = sl_job(1e-6);
  c.strain_measure = 2.5;
  c.series_blocks = 40;
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  ASSERT_TRUE(out.summary.target_reached.has_value());
  EXPECT_FALSE(*out.summary.target_reached);
  EXPECT_NEAR(out.summary.strain_measured, c.strain_measure, 1e-9);
  EXPECT_EQ(out.summary.S.samples, 40);
  // Without a target there is no verdict, and the same run measures the same.
  auto plain = c;
  plain.target_rel_error.reset();
  const auto untargeted = run_simulation(plain);
  EXPECT_FALSE(untargeted.summary.target_reached.has_value());
  EXPECT_EQ(untargeted.summary.S.mean, out.summary.S.mean);
}

TEST(TargetError, ResumingFromAMidRunCheckpointStopsAtTheSameBlockBitwise) {
  const auto c = sl_job(0.045);
  sj::test::CheckpointCapture at(20);  // inside the measured blocks, before the stop
  const auto full = run_simulation(c, at.hooks());
  ASSERT_EQ(full.status, RunOutcome::Status::kDone) << full.error;
  ASSERT_TRUE(at.state.has_value());
  ASSERT_GT(full.series.size(), 20u);
  const auto resumed = run_simulation(at.resume_config(c));
  ASSERT_EQ(resumed.status, RunOutcome::Status::kDone) << resumed.error;
  sj::test::expect_same_outcome(full, resumed);
  EXPECT_EQ(resumed.summary.target_reached, full.summary.target_reached);
  EXPECT_EQ(resumed.summary.strain_measured, full.summary.strain_measured);
}

TEST(TargetError, QuasiStaticStopsOnTheStressOfTheRelaxedStates) {
  const auto c = qs_job(0.35);
  const auto out = run_simulation(c);
  expect_stopped_at_target(out, c);
  ASSERT_TRUE(out.summary.jammed_fraction.has_value());
  EXPECT_EQ(out.summary.jammed_samples, out.summary.S.samples);
}

}  // namespace
