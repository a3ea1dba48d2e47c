// Blocking error estimate against an AR(1) series whose error of the mean is known exactly.
#include "common/dem/block_average.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "common/dem/rng.hpp"

using namespace sj::dem;

namespace {

std::vector<double> ar1(size_t n, double rho, uint64_t seed) {
  Rng rng(seed);
  std::vector<double> x(n);
  double v = 0;
  for (size_t i = 0; i < n; ++i) {
    // Box-Muller normal
    const double u1 = rng.uniform() + 1e-300, u2 = rng.uniform();
    const double g = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
    v = rho * v + std::sqrt(1 - rho * rho) * g;
    x[i] = v;
  }
  return x;
}

TEST(BlockAverage, IndependentSamplesGiveTheNaiveError) {
  const auto x = ar1(4096, 0.0, 1);
  const auto e = blocking_estimate(x);
  EXPECT_NEAR(e.err, 1.0 / std::sqrt(4096.0), 0.2 / std::sqrt(4096.0));
  EXPECT_TRUE(e.err_reliable);
}

TEST(BlockAverage, CorrelatedSamplesGiveTheTrueErrorNotTheNaiveOne) {
  // Var(mean) = (1/n)(1+rho)/(1-rho) for unit-variance AR(1): rho = 0.9 -> 19/n.
  const double rho = 0.9;
  const size_t n = 1 << 15;
  double ratio_sum = 0;
  const int trials = 8;
  for (int t = 0; t < trials; ++t) {
    const auto e = blocking_estimate(ar1(n, rho, 100 + t));
    ratio_sum += e.err / std::sqrt((1 + rho) / (1 - rho) / double(n));
  }
  EXPECT_NEAR(ratio_sum / trials, 1.0, 0.2);
  const auto naive = 1.0 / std::sqrt(double(n));
  EXPECT_GT(blocking_estimate(ar1(n, rho, 7)).err, 3 * naive);
}

TEST(BlockAverage, TooFewValuesAreFlaggedUnreliable) {
  const auto e = blocking_estimate(ar1(6, 0.99, 3));
  EXPECT_FALSE(e.err_reliable);
  EXPECT_GT(e.err, 0);
}

}  // namespace
