// The time-step limit (issue 9 item 2): the scheme's linear stability against exact limits, and
// the worst case (a dense packing at phi = 0.95 with every contact sticking) stable at the limit
// and visibly wrong at twice it (docs/engine.md "Time step"). The validator's side is
// tests/unit/spec/test_dt_limit.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/dem/dynamics.hpp"
#include "common/dem/prepare.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/stability.hpp"
#include "common/dem/stress.hpp"

using namespace sj::dem;

namespace {

TEST(SchemeStability, UndampedVerletLimitIsTwoOverSqrtLambda) {
  for (double lam : {1.0, 7.0, 123.0}) {
    const double exact = 2.0 / std::sqrt(lam);
    EXPECT_NEAR(scheme_dt_critical(lam, 0.0), exact, 1e-9 * exact) << lam;
    EXPECT_NEAR(scheme_spectral_radius(lam, 0.0, 0.99 * exact), 1.0, 1e-9);
    EXPECT_GT(scheme_spectral_radius(lam, 0.0, 1.01 * exact), 1.1);
  }
}

TEST(SchemeStability, PredictedDashpotAloneIsStableUpToOneOverLambda) {
  // x'' = -lam_d x' with v predicted as p + dt a: the velocity map has an eigenvalue -1 at
  // lam_d dt = 1 (trace 1 - 3b/2, determinant -b/2 with b = lam_d dt).
  for (double lam_d : {0.5, 7.0, 40.0}) {
    EXPECT_NEAR(scheme_dt_critical(0.0, lam_d), 1.0 / lam_d, 1e-9 / lam_d) << lam_d;
    EXPECT_LE(scheme_spectral_radius(0.0, lam_d, 0.99 / lam_d), 1.0 + 1e-12);
    EXPECT_GT(scheme_spectral_radius(0.0, lam_d, 1.02 / lam_d), 1.0 + 1e-3);
  }
}

TEST(SchemeStability, DampingLowersTheLimitBelowBothBounds) {
  const double lam = 7.0, lam_d = 7.0;
  const double dt = scheme_dt_critical(lam, lam_d);
  EXPECT_LT(dt, std::min(2.0 / std::sqrt(lam), 1.0 / lam_d));
  EXPECT_NEAR(scheme_spectral_radius(lam, lam_d, dt), 1.0, 1e-6);
  EXPECT_GT(scheme_spectral_radius(lam, lam_d, 1.01 * dt), 1.0 + 1e-4);
}

TEST(SchemeStability, DefaultConstantsGiveTheDocumentedLimits) {
  ContactParams p;
  EXPECT_NEAR(dt_stability_limit(p), 0.110, 0.0005);
  p.mu = 1.0;
  EXPECT_NEAR(dt_stability_limit(p), 0.0283, 0.00005);
  // The friction bound is the mode with spins of sticking contacts: 2 k_n + 6 k_t per contact.
  EXPECT_EQ(spring_eigen_bound(p), kStabilityZeff * 8.0);
}

// SLLOD stepped directly (past the validator's limit too, as bench/stability does) from one
// prepared packing at phi = 0.95 with mu = 1e3, so every contact sticks: returns the mean S over
// the second half of the strain (and the largest sampled kinetic energy per disk, translational
// plus rotational), NaN when the run failed (`failure` says how).
struct Stepped {
  double S = NAN, kinetic_max = 0;
};
Stepped stepped_stress(const SystemState& start, double dt, std::string* failure) {
  ContactParams p;
  p.mu = 1e3;
  Dynamics d;
  const double gamma_dot = 1e-3, strain = 0.04;
  EXPECT_TRUE(load_dynamics(d, start, p, gamma_dot, dt, 1, kDefaultSkin).ok());
  const double area = d.s.L * d.s.L;
  const int64_t steps = std::llround(strain / (gamma_dot * dt));
  Stepped out;
  double S = 0;
  int64_t samples = 0;
  for (int64_t k = 0; k < steps; ++k) {
    StepSample smp;
    const bool take = 2 * k >= steps;
    if (!sllod_step(d, take ? &smp : nullptr)) {
      *failure = d.failure;
      return out;
    }
    if (take) {
      S += shear_stress(smp.contacts, area);
      out.kinetic_max =
          std::max(out.kinetic_max,
                   stress_of(smp.contacts, smp.kinetic, area, int64_t(d.s.size())).kinetic_energy /
                       double(d.s.size()));
      ++samples;
    }
  }
  out.S = S / double(samples);
  return out;
}

TEST(WorstCaseStability, StickingDensePackingIsRightAtTheLimitAndWrongAtTwiceIt) {
  auto start = prepared_configuration(64, 0.95, 5, ContactParams{}, 1);
  ASSERT_TRUE(start.ok()) << start.error().to_string();
  ContactParams p;
  p.mu = 1e3;
  const double limit = dt_stability_limit(p);
  std::string failure;
  const Stepped ref = stepped_stress(start.value().state, limit / 4, &failure);
  ASSERT_TRUE(std::isfinite(ref.S)) << failure;
  const Stepped at = stepped_stress(start.value().state, limit, &failure);
  ASSERT_TRUE(std::isfinite(at.S)) << failure;
  const Stepped twice = stepped_stress(start.value().state, 2 * limit, &failure);
  std::printf(
      "S(limit/4) = %.6g, S(limit) = %.6g, S(2 limit) = %.6g; largest kinetic energy "
      "per disk %.3g, %.3g, %.3g %s\n",
      ref.S, at.S, twice.S, ref.kinetic_max, at.kinetic_max, twice.kinetic_max, failure.c_str());
  EXPECT_GT(ref.S, 1e-3);  // a loaded, jammed packing
  EXPECT_NEAR(at.S, ref.S, 0.005 * ref.S);
  EXPECT_LT(at.kinetic_max, 2 * ref.kinetic_max);
  // Past the limit the sticking spin modes grow: a loud runaway, or a stress far off with the
  // kinetic energy of the unstable modes (about 80% off and 2500 times the kinetic energy when
  // written).
  if (std::isfinite(twice.S)) {
    EXPECT_GT(std::abs(twice.S - ref.S), 0.3 * ref.S);
    EXPECT_GT(twice.kinetic_max, 100 * ref.kinetic_max);
  } else {
    EXPECT_NE(failure.find("runaway"), std::string::npos) << failure;
  }
}

}  // namespace
