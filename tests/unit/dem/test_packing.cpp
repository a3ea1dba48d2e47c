// Packing: species, box side from phi, determinism of the seeded start.
#include "common/dem/packing.hpp"

#include <gtest/gtest.h>

#include <map>

#include "common/dem/prepare.hpp"

using namespace sj::dem;

TEST(Packing, FourEqualSpeciesAndExactPhi) {
  auto s = random_configuration(400, 0.84, 7).value();
  std::map<double, int> count;
  for (double d : s.diameter) count[d]++;
  ASSERT_EQ(count.size(), 4u);
  for (auto& [d, c] : count) EXPECT_EQ(c, 100) << d;
  EXPECT_NEAR(packing_fraction(s), 0.84, 1e-12);
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_GE(s.x[i], 0);
    EXPECT_LT(s.x[i], s.L);
  }
}

TEST(Packing, RejectsBadNAndPhi) {
  EXPECT_EQ(random_configuration(6, 0.8, 1).error().field, "N");
  EXPECT_EQ(random_configuration(8, 1.2, 1).error().field, "phi");
}

TEST(Packing, PreparationIsDeterministicAndRemovesOverlapsBelowJamming) {
  ContactParams p;
  const auto prepared = prepared_configuration(200, 0.80, 3, p, 1).value();
  const SystemState& a = prepared.state;
  auto b = prepared_configuration(200, 0.80, 3, p, 1).value().state;
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  auto c = prepared_configuration(200, 0.80, 4, p, 1).value().state;
  // The preparation says how far FIRE got: below jamming it converges to the force tolerance.
  EXPECT_TRUE(prepared.report.fire_converged);
  EXPECT_GT(prepared.report.fire_iterations, 0);
  EXPECT_LT(prepared.report.fire_max_force, FireOptions{}.force_tol);
  EXPECT_NE(a.x, c.x);
  // Below phi_J the FIRE minimum has (almost) no overlap left.
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = i + 1; j < a.size(); ++j) {
      double dx = a.x[i] - a.x[j], dy = a.y[i] - a.y[j];
      dx -= a.L * std::round(dx / a.L);
      dy -= a.L * std::round(dy / a.L);
      const double ov = 0.5 * (a.diameter[i] + a.diameter[j]) - std::sqrt(dx * dx + dy * dy);
      worst = std::max(worst, ov);
    }
  EXPECT_LT(worst, 1e-6);
}
