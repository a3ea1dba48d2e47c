// run_simulation: bitwise determinism (same spec; any thread count; resumed from a checkpoint),
// steady-state bookkeeping, and loud failure where a run cannot be trusted.
#include "common/dem/run.hpp"

#include <gtest/gtest.h>

#include "tests/support/run_compare.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;

namespace {

RunConfig small_job() {
  RunConfig c;
  c.N = 64;
  c.phi = 0.86;
  c.gamma_dot = 1e-2;
  c.seed = 3;
  c.strain_transient = 0.05;
  c.strain_measure = 0.2;
  c.series_blocks = 20;
  return c;
}

using sj::test::expect_same_outcome;

TEST(Run, SameSpecGivesBitwiseTheSameResult) {
  const auto a = run_simulation(small_job());
  const auto b = run_simulation(small_job());
  ASSERT_EQ(a.status, RunOutcome::Status::kDone) << a.error;
  expect_same_outcome(a, b);
  auto other = small_job();
  other.seed = 4;
  EXPECT_NE(run_simulation(other).final_state.x, a.final_state.x);
}

TEST(Run, ThreadCountDoesNotChangeTheResult) {
  auto c = small_job();
  c.N = 1200;  // several row chunks, so the threaded path really splits work
  c.phi = 0.80;
  c.strain_measure = 0.04;
  c.strain_transient = 0.0;
  c.gamma_dot = 0.02;
  const auto one = run_simulation(c);
  c.threads = 2;
  c.exact_threads = true;  // below the size where the engine would choose 2 threads itself
  const auto two = run_simulation(c);
  ASSERT_EQ(one.status, RunOutcome::Status::kDone) << one.error;
  expect_same_outcome(one, two);
}

TEST(Run, ResumingFromAMidRunCheckpointEndsBitwiseEqual) {
  const auto c = small_job();
  sj::test::CheckpointCapture checkpoint(9);
  const auto full = run_simulation(c, checkpoint.hooks());
  ASSERT_TRUE(checkpoint.state.has_value());
  const auto resumed = run_simulation(checkpoint.resume_config(c));
  ASSERT_EQ(resumed.status, RunOutcome::Status::kDone) << resumed.error;
  expect_same_outcome(full, resumed);
  EXPECT_EQ(full.summary.steps, resumed.summary.steps);
}

TEST(Run, TransientRowsAreNotAveragedAndStrainIsAccounted) {
  const auto c = small_job();
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone);
  const int64_t transient = 5;  // 0.05 / (0.2/20)
  ASSERT_EQ(out.series.size(), size_t(transient + 20));
  double mean = 0;
  for (size_t k = transient; k < out.series.size(); ++k) mean += out.series[k].S;
  mean /= 20;
  EXPECT_NEAR(out.summary.S.mean, mean, 1e-15 * std::abs(mean) + 1e-18);
  EXPECT_NEAR(out.final_state.strain, 0.25, 1e-9);
  EXPECT_GT(out.summary.S.mean, 0);  // shear stress is positive under positive shear
  EXPECT_GT(out.summary.S.err, 0);
}

TEST(Run, CancelStopsAtTheNextBlock) {
  int blocks = 0;
  RunHooks hooks;
  hooks.on_block = [&](const BlockReport&) { ++blocks; };
  hooks.should_stop = [&] { return blocks >= 3; };
  const auto out = run_simulation(small_job(), hooks);
  EXPECT_EQ(out.status, RunOutcome::Status::kCancelled);
  EXPECT_EQ(out.series.size(), 3u);
}

TEST(Run, DeepOverlapFailsLoudlyNamingTheDisks) {
  auto c = small_job();
  c.init = sj::test::make_state(10.0, {5.0, 5.3, 1.0, 8.0}, {5.0, 5.0, 1.0, 8.0}, {1.0, 1.0, 1.0, 1.0});
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kFailed);
  EXPECT_NE(out.error.find("overlap of disks 0 and 1"), std::string::npos) << out.error;
}

TEST(Run, RunawayVelocityFailsAtOnce) {
  auto c = small_job();
  auto s = sj::test::make_state(10.0, {5.0, 1.0, 3.0, 8.0}, {5.0, 1.0, 7.0, 8.0}, {1.0, 1.0, 1.0, 1.0});
  s.px[2] = 1e3;
  c.init = s;
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kFailed);
  EXPECT_NE(out.error.find("runaway"), std::string::npos) << out.error;
}

TEST(Run, BadConfigurationsAreRejectedNamingTheField) {
  auto c = small_job();
  c.dt = 0.5;
  EXPECT_EQ(run_simulation(c).status, RunOutcome::Status::kFailed);
  EXPECT_NE(run_simulation(c).error.find("dt"), std::string::npos);
  c = small_job();
  auto s = sj::test::make_state(10.0, {5.0, 1.0}, {5.0, 1.0}, {1.0, 1.0});
  s.x[1] = NAN;
  c.init = s;
  EXPECT_NE(run_simulation(c).error.find("init.position"), std::string::npos);
  c = small_job();
  c.gamma_dot = 0;
  EXPECT_NE(run_simulation(c).error.find("gamma_dot"), std::string::npos);
}

}  // namespace

namespace {

// Far below jamming the flow is inertial (Bagnold): S and P grow as gamma_dot^2.
TEST(Run, BagnoldScalingBelowJamming) {
  auto job = [](double gdot) {
    RunConfig c;
    c.N = 256;
    c.phi = 0.65;
    c.gamma_dot = gdot;
    c.seed = 1;
    c.strain_transient = 1.0;
    c.strain_measure = 2.0;
    c.series_blocks = 50;
    auto out = run_simulation(c);
    EXPECT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
    return out.summary;
  };
  const auto slow = job(2e-3), fast = job(8e-3);
  auto exponent = [](const Estimate& a, const Estimate& b, double& sigma) {
    sigma = std::hypot(a.err / a.mean, b.err / b.mean) / std::log(4.0);
    return std::log(b.mean / a.mean) / std::log(4.0);
  };
  double sS = 0, sP = 0;
  const double eS = exponent(slow.S, fast.S, sS), eP = exponent(slow.P, fast.P, sP);
  EXPECT_NEAR(eS, 2.0, 3 * sS + 0.05) << "S exponent " << eS << " +/- " << sS;
  EXPECT_NEAR(eP, 2.0, 3 * sP + 0.05) << "P exponent " << eP << " +/- " << sP;
  EXPECT_LT(sS, 0.15);  // the test must be able to tell 2 from, e.g., the jammed regime's ~0.5
}

}  // namespace
