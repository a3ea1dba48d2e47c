// Effective samples and the S-P covariance (issue 9 items 3 and the QS jammed fraction):
// integrated autocorrelation times of series with known answers, and blocking_covariance of
// perfectly correlated, anticorrelated and independent series.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/dem/autocorrelation.hpp"
#include "common/dem/block_average.hpp"
#include "common/dem/rng.hpp"

using namespace sj::dem;

namespace {

// Standard normal deviates by Box-Muller on the project's own generator (portable for a seed).
std::vector<double> white_noise(size_t n, uint64_t seed) {
  Rng rng(seed);
  std::vector<double> v(n);
  for (size_t k = 0; k < n; k += 2) {
    const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    v[k] = r * std::cos(2 * M_PI * u2);
    if (k + 1 < n) v[k + 1] = r * std::sin(2 * M_PI * u2);
  }
  return v;
}

// x_k = a x_{k-1} + noise: rho(t) = a^t, tau_int = 1/2 + a/(1-a) = (1+a) / (2 (1-a)).
std::vector<double> ar1(size_t n, double a, uint64_t seed) {
  auto e = white_noise(n, seed);
  std::vector<double> x(n);
  x[0] = e[0] / std::sqrt(1 - a * a);
  for (size_t k = 1; k < n; ++k) x[k] = a * x[k - 1] + e[k];
  return x;
}

TEST(Autocorrelation, Ar1SeriesHaveTheirKnownIntegratedTime) {
  for (double a : {0.5, 0.8, 0.9}) {
    const double exact = (1 + a) / (2 * (1 - a));
    const auto x = ar1(20000, a, 7);
    const auto tau = integrated_autocorrelation_time(x);
    ASSERT_TRUE(tau.has_value());
    EXPECT_NEAR(*tau, exact, 0.2 * exact) << "a = " << a;
    EXPECT_NEAR(effective_samples({x}), 20000 / (2 * exact), 0.2 * 20000 / (2 * exact));
  }
}

TEST(Autocorrelation, WhiteNoiseHasAboutNIndependentSamples) {
  const auto x = white_noise(4000, 3);
  const auto tau = integrated_autocorrelation_time(x);
  ASSERT_TRUE(tau.has_value());
  EXPECT_NEAR(*tau, 0.5, 0.1);
  const double n_eff = effective_samples({x});
  EXPECT_GE(n_eff, 0.8 * 4000);
  EXPECT_LE(n_eff, 4000);
}

TEST(Autocorrelation, ConstantAndShortSeriesHaveNoMeasurableTime) {
  const std::vector<double> flat(100, 0.25);
  EXPECT_FALSE(integrated_autocorrelation_time(flat).has_value());
  EXPECT_EQ(effective_samples({flat}), 100.0);
  EXPECT_FALSE(integrated_autocorrelation_time({1.0, 2.0, 3.0}).has_value());
  EXPECT_EQ(effective_samples({}), 0.0);
  // The most correlated series sets the count.
  const auto x = ar1(20000, 0.8, 9), w = white_noise(20000, 5);
  EXPECT_EQ(effective_samples({w, x, flat}), effective_samples({x}));
}

TEST(BlockingCovariance, PerfectlyCorrelatedSeriesGiveTheProductOfTheirErrors) {
  const auto x = ar1(1024, 0.5, 11);
  std::vector<double> y(x.size()), z(x.size());
  for (size_t k = 0; k < x.size(); ++k) {
    y[k] = 3.0 * x[k] + 1.0;
    z[k] = -2.0 * x[k];
  }
  const Estimate ex = blocking_estimate(x), ey = blocking_estimate(y), ez = blocking_estimate(z);
  EXPECT_NEAR(blocking_covariance(x, y, ex, ey), ex.err * ey.err, 1e-12 * ex.err * ey.err);
  EXPECT_NEAR(blocking_covariance(x, z, ex, ez), -ex.err * ez.err, 1e-12 * ex.err * ez.err);
  EXPECT_NEAR(blocking_covariance(x, x, ex, ex), ex.err * ex.err, 1e-12 * ex.err * ex.err);
}

TEST(BlockingCovariance, IndependentSeriesGiveNearlyNone) {
  const auto a = white_noise(4096, 21), b = white_noise(4096, 22);
  const Estimate ea = blocking_estimate(a), eb = blocking_estimate(b);
  const double cov = blocking_covariance(a, b, ea, eb);
  // The correlation coefficient of independent series scatters as 1/sqrt(n) at the level used.
  const double n = double(a.size() >> std::max(ea.level, eb.level));
  EXPECT_LT(std::abs(cov), 3.0 / std::sqrt(n) * ea.err * eb.err);
  // A constant series has no covariance with anything.
  const std::vector<double> flat(4096, 1.0);
  EXPECT_EQ(blocking_covariance(a, flat, ea, blocking_estimate(flat)), 0.0);
}

}  // namespace
