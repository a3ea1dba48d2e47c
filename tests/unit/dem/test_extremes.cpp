// The extremes of the parameter space (issue 9 item 4), each a short run checked against a
// known answer, or refused with a clear error: the smallest box, N = 1e5, an accumulated strain
// of 1e4, gamma_dot from 1e-8 to 1e-1, phi from 0.3 to 0.95, mu = 1e3, and runs that blow up
// failing loudly with nothing non-finite in their summary. dt at and past its limits:
// test_stability.cpp and tests/unit/spec/test_dt_limit.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "common/dem/evaluate_forces.hpp"
#include "common/dem/packing.hpp"
#include "common/dem/prepare.hpp"
#include "common/dem/run.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/stability.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;

namespace {

RunConfig sllod(int64_t N, double phi, double gamma_dot, double strain_measure) {
  RunConfig c;
  c.N = N;
  c.phi = phi;
  c.gamma_dot = gamma_dot;
  c.seed = 4;
  c.strain_transient = 0.0;
  c.strain_measure = strain_measure;
  c.series_blocks = 4;
  return c;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(Extremes, TheSmallestSeededBoxRunsAndOneFewerRowOfDisksIsRefusedSayingWhy) {
  const double side = 2.0 * (1.0 + kPreparationSkin);  // largest disk 1.0, FIRE's skin 0.3
  for (double phi : {0.3, 0.6, 0.75, 0.84, 0.95}) {
    const int64_t n = smallest_seeded_N(phi);
    EXPECT_GE(box_side(n, phi), side) << phi;
    if (n > 4) {
      EXPECT_LT(box_side(n - 4, phi), side) << phi;
    }
    auto c = sllod(n, phi, 1e-3, 4 * 10 * 1e-3 * 0.05);  // 4 blocks of 10 steps
    const auto out = run_simulation(c);
    EXPECT_EQ(out.status, RunOutcome::Status::kDone) << "phi " << phi << ": " << out.error;
    EXPECT_TRUE(std::isfinite(out.summary.S.mean));
    if (n == 4) continue;
    c.N = n - 4;
    const auto st = validate_run_config(c);
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().field, "N");
    EXPECT_TRUE(contains(st.error().message, "smallest N at this phi is " + std::to_string(n)))
        << st.error().message;
    EXPECT_TRUE(contains(st.error().message, "minimum image")) << st.error().message;
    const auto refused = run_simulation(c);
    EXPECT_EQ(refused.status, RunOutcome::Status::kFailed);
    EXPECT_TRUE(contains(refused.error, "N: box side")) << refused.error;
  }
  // Why the preparation's skin, not only the run's 0.2, sets the bound: N = 8 at phi = 0.75 has
  // L = 2.48, enough for the run's list (2.4) but not for FIRE's (2.6).
  ASSERT_GT(box_side(8, 0.75), 2.0 * (1.0 + kDefaultSkin));
  ASSERT_LT(box_side(8, 0.75), side);
  auto prepared = prepared_configuration(8, 0.75, 1, ContactParams{}, 1);
  ASSERT_FALSE(prepared.ok());
  EXPECT_TRUE(contains(prepared.error().message, "minimum image")) << prepared.error().message;
}

TEST(Extremes, AnInitBoxTooSmallForTheListIsRefusedBeforeTheRun) {
  auto c = sllod(0, 0, 1e-3, 0.01);
  c.init = sj::test::make_state(2.39, {0.5, 1.7}, {0.5, 1.7}, {1.0, 1.0});
  const auto st = validate_run_config(c);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().field, "init.L");
  EXPECT_TRUE(contains(st.error().message, "2.4")) << st.error().message;
  c.init->L = 2.4;
  EXPECT_TRUE(validate_run_config(c).ok()) << validate_run_config(c).error().to_string();
}

// n_side^2 equal unit disks on a square lattice of spacing a < 1 (four contacts each).
SystemState square_lattice(int n_side, double a) {
  SystemState s;
  resize_state(s, size_t(n_side) * size_t(n_side));
  s.L = n_side * a;
  for (int r = 0; r < n_side; ++r)
    for (int k = 0; k < n_side; ++k) {
      const size_t i = size_t(r) * n_side + k;
      s.x[i] = (k + 0.5) * a;
      s.y[i] = (r + 0.5) * a;
      s.diameter[i] = 1.0;
    }
  return s;
}

TEST(Extremes, HundredThousandDisksRunAShortShearWithTheLatticePressure) {
  // 317^2 = 100489 disks, overlap 0.01: P = 2 contacts per disk * a * k_n (1 - a) / (2 a^2)
  // = (1 - a) / a. Forty steps of slow shear change it only at second order in the strain.
  const double a = 0.99;
  auto c = sllod(0, 0, 1e-3, 4 * 10 * 1e-3 * 0.05);
  c.init = square_lattice(317, a);
  ASSERT_GE(c.init->size(), 100000u);
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  EXPECT_EQ(out.summary.steps, 40);
  EXPECT_TRUE(std::isfinite(out.summary.S.mean));
  EXPECT_NEAR(out.summary.P.mean, (1 - a) / a, 1e-3 * (1 - a) / a);
  EXPECT_NEAR(out.summary.z.mean, 4.0, 1e-12);
}

TEST(Extremes, AStateAtStrainTenThousandBehavesAsAtItsFractionalPart) {
  // The Lees-Edwards offset is (strain mod 1) L: a configuration at strain 10000.3 must see the
  // same images, forces and dynamics as at 0.3, to rounding of the strain's fraction (1e-12).
  // The start: a dense packing sheared to strain 0.3 (its images are those of that strain).
  const auto sheared = run_simulation(sllod(64, 0.9, 1e-2, 0.3));
  ASSERT_EQ(sheared.status, RunOutcome::Status::kDone) << sheared.error;
  SystemState near = sheared.final_state, far = near;
  ASSERT_NEAR(near.strain, 0.3, 1e-12);
  far.strain += 10000.0;
  ASSERT_NE(far.strain - std::floor(far.strain), near.strain);  // not bitwise equal: a real check
  const auto fn = evaluate_forces(near, ContactParams{}, 1e-3).value();
  const auto ff = evaluate_forces(far, ContactParams{}, 1e-3).value();
  ASSERT_EQ(fn.z, ff.z);
  double f_max = 0, f_diff = 0;
  for (size_t i = 0; i < near.size(); ++i) {
    f_max = std::max(f_max, std::hypot(fn.fx[i], fn.fy[i]));
    f_diff = std::max(f_diff, std::hypot(fn.fx[i] - ff.fx[i], fn.fy[i] - ff.fy[i]));
  }
  EXPECT_GT(f_max, 1e-3);
  EXPECT_LT(f_diff, 1e-9 * f_max);
  EXPECT_NEAR(ff.S, fn.S, 1e-9 * std::abs(fn.S));
  auto c = sllod(0, 0, 1e-3, 4 * 50 * 1e-3 * 0.05);
  c.init = near;
  const auto run_near = run_simulation(c);
  c.init = far;
  const auto run_far = run_simulation(c);
  ASSERT_EQ(run_near.status, RunOutcome::Status::kDone) << run_near.error;
  ASSERT_EQ(run_far.status, RunOutcome::Status::kDone) << run_far.error;
  EXPECT_NEAR(run_far.final_state.strain, near.strain + 10000.0 + c.strain_measure, 1e-9);
  ASSERT_EQ(run_far.series.size(), run_near.series.size());
  for (size_t k = 0; k < run_far.series.size(); ++k)
    EXPECT_NEAR(run_far.series[k].S, run_near.series[k].S, 1e-8 * std::abs(run_near.series[k].S));
}

TEST(Extremes, SlowestShearBelowJammingCarriesNoStressAboveItTheStaticOne) {
  // gamma_dot = 1e-8 over a strain of 2e-6 (4000 steps). Below jamming the relaxed start has no
  // overlaps and Bagnold's S ~ gamma_dot^2 is 1e-16: nothing measurable. Above jamming the
  // stress is the static packing's plus an elastic G * gamma ~ 1e-7.
  for (double phi : {0.5, 0.9}) {
    auto c = sllod(64, phi, 1e-8, 2e-6);
    const auto out = run_simulation(c);
    ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
    auto start = prepared_configuration(64, phi, c.seed, ContactParams{}, 1);
    ASSERT_TRUE(start.ok());
    const auto f = evaluate_forces(start.value().state, ContactParams{}, 0.0).value();
    std::printf("phi %.2f: S %.3g (static %.3g), P %.3g (static %.3g)\n", phi, out.summary.S.mean,
                f.S, out.summary.P.mean, f.P);
    if (phi < 0.84) {
      EXPECT_LT(std::abs(out.summary.S.mean), 1e-10);
      EXPECT_LT(out.summary.P.mean, 1e-9);
    } else {
      EXPECT_GT(f.P, 1e-3);
      EXPECT_NEAR(out.summary.S.mean, f.S, 1e-6);
      EXPECT_NEAR(out.summary.P.mean, f.P, 1e-4 * f.P);
    }
  }
}

TEST(Extremes, FastestShearBelowJammingFollowsBagnold) {
  // gamma_dot = 1e-1 at phi = 0.5 against 2.5e-2: S ~ gamma_dot^2 (exponent 2).
  auto job = [](double gdot) {
    auto c = sllod(256, 0.5, gdot, 3.0);
    c.strain_transient = 1.0;
    c.series_blocks = 48;
    auto out = run_simulation(c);
    EXPECT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
    return out.summary.S;
  };
  const Estimate slow = job(2.5e-2), fast = job(1e-1);
  const double exponent = std::log(fast.mean / slow.mean) / std::log(4.0);
  const double sigma = std::hypot(slow.err / slow.mean, fast.err / fast.mean) / std::log(4.0);
  std::printf("Bagnold exponent %.3f +/- %.3f\n", exponent, sigma);
  EXPECT_NEAR(exponent, 2.0, 3 * sigma + 0.1);
  EXPECT_LT(sigma, 0.2);
}

TEST(Extremes, DensestPackingHasAYieldStress) {
  // phi = 0.95: S stays finite as gamma_dot -> 0 (Bagnold would drop it 100-fold per decade).
  auto job = [](double gdot) {
    auto c = sllod(64, 0.95, gdot, 0.1);
    c.strain_transient = 0.05;
    c.series_blocks = 10;
    auto out = run_simulation(c);
    EXPECT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
    return out.summary.S.mean;
  };
  const double slow = job(1e-4), fast = job(1e-3);
  std::printf("phi 0.95: S(1e-4) = %.4g, S(1e-3) = %.4g\n", slow, fast);
  EXPECT_GT(slow, 1e-3);
  EXPECT_GT(slow / fast, 0.3);
}

TEST(Extremes, DilutePackingFlowsWithKineticStress) {
  // phi = 0.3 at gamma_dot = 1e-1: runs; collisions are rare and the stress is largely kinetic.
  auto c = sllod(64, 0.3, 1e-1, 2.0);
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  EXPECT_GT(out.summary.S.mean, 0.0);
  EXPECT_GT(out.summary.S_kin.mean, 0.0);
  EXPECT_TRUE(std::isfinite(out.summary.P.mean));
}

TEST(Extremes, LargestFrictionRunsAndSticks) {
  auto c = sllod(64, 0.9, 1e-3, 0.02);
  c.contact.mu = 1e3;
  c.dt = 0.025;
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  EXPECT_GT(out.summary.S.mean, 0.0);
  EXPECT_FALSE(out.final_state.contacts.empty());
}

void expect_finite_summary(const RunSummary& s) {
  for (const Estimate* e : {&s.S, &s.P, &s.S_kin, &s.P_kin, &s.z, &s.z_nr}) {
    EXPECT_TRUE(std::isfinite(e->mean));
    EXPECT_TRUE(std::isfinite(e->err));
  }
  EXPECT_TRUE(std::isfinite(s.S_P_cov));
  EXPECT_TRUE(std::isfinite(s.strain_measured));
}

TEST(Extremes, ABlowUpFailsLoudlyAndLeavesNothingNonFinite) {
  // A disk thrown at speed 1e3 into a dense packing, and an overlap of 60% of the contact
  // distance: both fail at once, naming what went wrong; nothing non-finite is reported.
  auto prepared = prepared_configuration(64, 0.9, 2, ContactParams{}, 1);
  ASSERT_TRUE(prepared.ok());
  auto c = sllod(0, 0, 1e-3, 0.01);
  c.init = prepared.value().state;
  c.init->px[5] = 1e3;
  const auto thrown = run_simulation(c);
  EXPECT_EQ(thrown.status, RunOutcome::Status::kFailed);
  EXPECT_TRUE(contains(thrown.error, "runaway")) << thrown.error;
  expect_finite_summary(thrown.summary);
  c.init = sj::test::make_state(10.0, {5.0, 5.4}, {5.0, 5.0}, {1.0, 1.0});
  const auto deep = run_simulation(c);
  EXPECT_EQ(deep.status, RunOutcome::Status::kFailed);
  EXPECT_TRUE(contains(deep.error, "overlap")) << deep.error;
  expect_finite_summary(deep.summary);
  // Non-finite input never starts.
  c.init->py[0] = NAN;
  const auto nan_in = run_simulation(c);
  EXPECT_EQ(nan_in.status, RunOutcome::Status::kFailed);
  EXPECT_TRUE(contains(nan_in.error, "init.velocity")) << nan_in.error;
}

TEST(Extremes, SpinRunawaysAndRotationalEnergyFailLoudly) {
  // Frictional path, disks 2.5 apart (no contact). A rim speed of 100 trips the step's spin
  // check; spins of 80 (rim speed 40, under that check) carry 400 rotational kinetic energy per
  // disk, which the block's health check counts (limit kMaxKineticPerDisk).
  std::vector<double> x, y;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) {
      x.push_back(1.25 + 2.5 * k);
      y.push_back(1.25 + 2.5 * r);
    }
  auto c = sllod(0, 0, 1e-3, 0.004);
  c.contact.mu = 0.5;
  c.dt = 0.02;
  c.init = sj::test::make_state(10.0, x, y, std::vector<double>(16, 1.0));
  c.init->omega[3] = 200.0;
  const auto spun = run_simulation(c);
  EXPECT_EQ(spun.status, RunOutcome::Status::kFailed);
  EXPECT_TRUE(contains(spun.error, "rim speed from spin")) << spun.error;
  c.init->omega.assign(16, 80.0);
  const auto rotating = run_simulation(c);
  EXPECT_EQ(rotating.status, RunOutcome::Status::kFailed);
  EXPECT_TRUE(contains(rotating.error, "kinetic energy runaway: 400")) << rotating.error;
  // The same spins at a tenth are a legal, if odd, state: the run completes.
  c.init->omega.assign(16, 8.0);
  EXPECT_EQ(run_simulation(c).status, RunOutcome::Status::kDone);
}

TEST(Extremes, StiffContactsAtHighPhiRunWithTheirOwnTimeScale) {
  // k_n = 1e6: the validator's dt (stability limit ~6e-4) and speeds ~ sqrt(k_n) delta, which
  // a runaway threshold written for k_n = 1 used to call a blow-up on FIRE's first step.
  auto c = sllod(64, 0.90, 1e-3, 0.004);
  c.contact.k_n = 1e6;
  c.dt = 0.8 * dt_stability_limit(c.contact);
  c.strain_transient = 0.002;
  c.series_blocks = 4;
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  EXPECT_TRUE(std::isfinite(out.summary.S.mean));
  // Pressure of an overlapping packing scales with k_n: far above the k_n = 1 value (~0.05).
  EXPECT_GT(out.summary.P.mean, 1e3);
}

}  // namespace
