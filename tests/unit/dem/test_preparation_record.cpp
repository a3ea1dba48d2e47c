// The preparation's FIRE record (issue 9 item 5): a seeded run reports how FIRE
// converged, a resumed run keeps the record of the job's original start, and a
// runaway inside FIRE is an error that fails the job instead of leaving a
// silently unconverged start.
#include <gtest/gtest.h>

#include <string>

#include "common/dem/dynamics.hpp"
#include "common/dem/prepare.hpp"
#include "common/dem/run.hpp"
#include "tests/support/run_compare.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;

namespace {

RunConfig job() {
  RunConfig c;
  c.N = 64;
  c.phi = 0.86;
  c.gamma_dot = 1e-3;
  c.seed = 5;
  c.strain_transient = 0.005;
  c.strain_measure = 0.01;
  c.series_blocks = 4;
  return c;
}

TEST(PreparationRecord, ASeededRunReportsFiresConvergence) {
  const auto out = run_simulation(job());
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  ASSERT_TRUE(out.summary.preparation.has_value());
  const auto &rep = *out.summary.preparation;
  EXPECT_GT(rep.fire_iterations, 10);
  EXPECT_LE(rep.fire_iterations, FireOptions{}.max_iterations);
  EXPECT_EQ(rep.fire_converged, rep.fire_max_force < FireOptions{}.force_tol);
  // The same numbers as the preparation itself.
  auto prepared = prepared_configuration(64, 0.86, 5, ContactParams{}, 1);
  ASSERT_TRUE(prepared.ok());
  EXPECT_EQ(prepared.value().report.fire_iterations, rep.fire_iterations);
  EXPECT_EQ(prepared.value().report.fire_max_force, rep.fire_max_force);
  EXPECT_EQ(prepared.value().report.fire_converged, rep.fire_converged);
  // A run from a given configuration had no preparation.
  auto c = job();
  c.init = out.final_state;
  const auto continued = run_simulation(c);
  ASSERT_EQ(continued.status, RunOutcome::Status::kDone) << continued.error;
  EXPECT_FALSE(continued.summary.preparation.has_value());
}

TEST(PreparationRecord, AResumedRunKeepsTheOriginalRecord) {
  const auto c = job();
  sj::test::CheckpointCapture at(3);
  const auto full = run_simulation(c, at.hooks());
  ASSERT_EQ(full.status, RunOutcome::Status::kDone) << full.error;
  ASSERT_TRUE(at.point.preparation.has_value());
  const auto resumed = run_simulation(at.resume_config(c));
  ASSERT_EQ(resumed.status, RunOutcome::Status::kDone) << resumed.error;
  sj::test::expect_same_outcome(full, resumed);
  ASSERT_TRUE(resumed.summary.preparation.has_value());
  EXPECT_EQ(resumed.summary.preparation->fire_iterations,
            full.summary.preparation->fire_iterations);
  EXPECT_EQ(resumed.summary.preparation->fire_max_force,
            full.summary.preparation->fire_max_force);
  EXPECT_EQ(resumed.summary.preparation->fire_converged,
            full.summary.preparation->fire_converged);
}

TEST(PreparationRecord, ARunawayInsideFireIsAnError) {
  // FIRE is hard to blow up: its dt is capped by the stability limit and its
  // restarts stop every disk when the power turns negative (a periodic packing
  // at phi ~ 3.5 with restarts off still converges). An integration that does
  // go non-finite inside it must end FIRE with an error, not a silently
  // "unconverged" start: k_n = 1e308 (beyond anything the validator accepts)
  // overflows the net force on a disk pushed by three overlapping neighbours
  // from one side to inf (and its stability limit to 0), the step's speed check
  // catches the non-finite kick, and FIRE reports it.
  ContactParams p;
  p.k_n = 1e308;
  Dynamics d;
  ASSERT_TRUE(load_dynamics(d,
                            sj::test::make_state(10.0, {5.0, 5.05, 5.1, 5.15},
                                                 {5.0, 5.0, 5.0, 5.0},
                                                 {1.0, 1.0, 1.0, 1.0}),
                            p, 0.0, 1e-4, 1, 0.2)
                  .ok());
  auto fire = fire_minimize(d, FireOptions{});
  ASSERT_FALSE(fire.ok()) << fire.value().iterations
                          << " iterations, max force "
                          << fire.value().max_force;
  EXPECT_NE(fire.error().message.find("preparation (FIRE) failed"),
            std::string::npos)
      << fire.error().message;
  EXPECT_NE(fire.error().message.find("runaway"), std::string::npos)
      << fire.error().message;
  // A mild overlap of the same disks minimises fine: the error is the runaway,
  // not the start.
  Dynamics mild;
  ASSERT_TRUE(load_dynamics(mild,
                            sj::test::make_state(10.0, {5.0, 5.95}, {5.0, 5.0},
                                                 {1.0, 1.0}),
                            ContactParams{}, 0.0, 0.05, 1, 0.2)
                  .ok());
  auto ok = fire_minimize(mild, FireOptions{});
  ASSERT_TRUE(ok.ok()) << ok.error().to_string();
  EXPECT_TRUE(ok.value().converged);
}

TEST(PreparationRecord, FiresTimeStepGrowthIsCappedByTheStabilityLimit) {
  // A packing in balance under k_n = 1 is re-minimised under k_n = 1e4: its
  // forces, 1e4 times the residual, are just above the tolerance, so FIRE runs
  // downhill and grows dt. Uncapped at dt_max = 0.2 it would pass the critical
  // dt 2 / sqrt(lam) ~ 0.008 of these springs within a few dozen steps and run
  // away; capped at dt_stability_limit it converges.
  auto prepared = prepared_configuration(64, 0.9, 7, ContactParams{}, 1);
  ASSERT_TRUE(prepared.ok());
  ContactParams stiff;
  stiff.k_n = 1e4;
  Dynamics d;
  ASSERT_TRUE(
      load_dynamics(d, prepared.value().state, stiff, 0.0, 1e-3, 1, 0.2).ok());
  FireOptions o;
  o.force_tol = 1e-9;
  ASSERT_GT(residual(d).force, o.force_tol);
  auto fire = fire_minimize(d, o);
  ASSERT_TRUE(fire.ok()) << fire.error().to_string();
  EXPECT_GT(fire.value().iterations, 5 * o.delay);
  EXPECT_TRUE(fire.value().converged) << fire.value().max_force;
  // The check can fail: the same FIRE loop (public fire_mix) without the cap,
  // from its default dt_start = 0.05, runs away.
  Dynamics uncapped;
  ASSERT_TRUE(
      load_dynamics(uncapped, prepared.value().state, stiff, 0.0, 0.05, 1, 0.2)
          .ok());
  uncapped.params.eta_n = 0.0;
  FireMixState mix{o.alpha_start, 0};
  bool ran_away = false;
  for (int k = 0; k < 200 && !ran_away; ++k) {
    ran_away = !sllod_step(uncapped, nullptr);
    if (!ran_away)
      fire_mix(uncapped, mix, o);
  }
  EXPECT_TRUE(ran_away);
}

} // namespace
