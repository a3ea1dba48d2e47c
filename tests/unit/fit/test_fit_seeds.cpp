// Seed aggregation (one rule for /api/points and the bootstrap), the effective number of jammed
// samples in the finite-size-scaling likelihood, and the bootstrap over seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/unit/fit/synthetic.hpp"

namespace sj::fit {
namespace {

using testing::param;

TEST(FitSeeds, CombineTakesTheLargerOfStatisticalAndScatterErrors) {
  const SeedMean a = combine_seed_means({1.0, 1.0}, {0.3, 0.4});
  EXPECT_DOUBLE_EQ(a.mean, 1.0);
  EXPECT_DOUBLE_EQ(a.err, 0.25);  // sqrt(0.09 + 0.16) / 2
  const SeedMean b = combine_seed_means({1.0, 3.0}, {0.01, 0.01});
  EXPECT_DOUBLE_EQ(b.mean, 2.0);
  EXPECT_DOUBLE_EQ(b.err, std::sqrt(2.0) / std::sqrt(2.0));  // scatter sqrt(2) / sqrt(2)
}

TEST(FitSeeds, PointFromSeedsPoolsEveryField) {
  Point base;
  base.phi = 0.84, base.gamma_dot = 1e-6, base.N = 256, base.mu_text = "0";
  base.S = 99;  // replaced
  std::vector<SeedValue> seeds(2);
  seeds[0] = {1.0, 0.1, 10.0, 1.0, 0.05, 0.25, 40, 10.0};
  seeds[1] = {1.0, 0.1, 10.0, 1.0, 0.05, 0.75, 20, std::nan("")};
  const Point p = point_from_seeds(base, seeds);
  EXPECT_EQ(p.phi, 0.84);
  EXPECT_EQ(p.mu_text, "0");
  EXPECT_DOUBLE_EQ(p.S, 1.0);
  EXPECT_DOUBLE_EQ(p.S_err, 0.1 / std::sqrt(2.0));
  // Each seed has correlation 0.05 / (0.1 * 1) = 0.5; the combined point keeps it.
  EXPECT_NEAR(p.S_P_cov / (p.S_err * p.P_err), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(p.jammed_fraction, (0.25 * 40 + 0.75 * 20) / 60);
  EXPECT_EQ(p.samples, 60);
  EXPECT_DOUBLE_EQ(p.samples_effective, 10.0 + 20.0);  // the unknown one counts its samples
  EXPECT_EQ(p.seeds.size(), 2u);
  // One seed without the covariance makes the point's covariance unknown, not 0.
  seeds[1].S_P_cov = std::nan("");
  EXPECT_TRUE(std::isnan(point_from_seeds(base, seeds).S_P_cov));
  for (auto& s : seeds) s.samples_effective = std::nan("");
  EXPECT_TRUE(std::isnan(point_from_seeds(base, seeds).samples_effective));
}

TEST(FitSeeds, PerfectlyCorrelatedDuplicatesWithEffectiveCountsGiveTheSameFit) {
  const auto original = testing::jf_points(testing::JfTruth{}, 3);
  auto doubled = original;
  for (Point& p : doubled) {
    p.samples *= 2;  // every sample measured twice: pairs perfectly correlated
    p.samples_effective = double(p.samples / 2);
  }
  FitOptions o;
  const FitResult a = fit(original, o).value(), b = fit(doubled, o).value();
  ASSERT_TRUE(a.converged) << a.message;
  ASSERT_TRUE(b.converged) << b.message;
  for (const char* name : {"phi_J", "alpha", "b", "dx"}) {
    EXPECT_EQ(param(a, name).value, param(b, name).value) << name;
    EXPECT_EQ(param(a, name).stderr_, param(b, name).stderr_) << name;
  }
  // Counting the duplicates as independent shrinks the errors by about sqrt(2): the bias this
  // column exists to remove.
  for (Point& p : doubled) p.samples_effective = std::nan("");
  const FitResult naive = fit(doubled, o).value();
  ASSERT_TRUE(naive.converged) << naive.message;
  EXPECT_NEAR(param(naive, "phi_J").stderr_ / param(a, "phi_J").stderr_, 1 / std::sqrt(2.0), 0.1);
  EXPECT_NE(b.message.find("samples_effective independent samples"), std::string::npos);
  EXPECT_NE(naive.message.find("counting every sample as independent"), std::string::npos);
}

TEST(FitSeeds, EffectiveCountEqualToSamplesIsBitwiseTheOldLikelihood) {
  auto pts = testing::jf_points(testing::JfTruth{}, 8);
  const FitResult unknown = fit(pts, FitOptions{}).value();
  for (Point& p : pts) p.samples_effective = double(p.samples);
  const FitResult equal = fit(pts, FitOptions{}).value();
  ASSERT_EQ(unknown.params.size(), equal.params.size());
  for (size_t k = 0; k < unknown.params.size(); ++k) {
    EXPECT_EQ(unknown.params[k].second.value, equal.params[k].second.value);
    EXPECT_EQ(unknown.params[k].second.stderr_, equal.params[k].second.stderr_);
  }
  EXPECT_EQ(unknown.chi2, equal.chi2);
}

TEST(FitSeeds, EffectiveCountsChangeTheLikelihoodWeights) {
  auto pts = testing::jf_points(testing::JfTruth{}, 5);
  FitOptions o;
  const FitResult a = fit(pts, o).value();
  for (Point& p : pts) p.samples_effective = double(p.samples) / 4;
  const FitResult quarter = fit(pts, o).value();
  ASSERT_TRUE(quarter.converged) << quarter.message;
  // A quarter of the information: errors about twice as large, same centre (the deviance scales).
  EXPECT_NEAR(param(quarter, "phi_J").value, param(a, "phi_J").value, 1e-6);
  EXPECT_NEAR(param(quarter, "phi_J").stderr_ / param(a, "phi_J").stderr_, 2.0, 0.05);
}

TEST(FitSeeds, BadEffectiveCountOrCovarianceNamesTheField) {
  auto pts = testing::jf_points(testing::JfTruth{}, 5);
  pts[2].samples_effective = -1;
  auto r = fit(pts, FitOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "points[2].samples_effective");
  pts[2].samples_effective = 3;
  pts[4].S = 1, pts[4].S_err = 0.1, pts[4].P = 1, pts[4].P_err = 0.1, pts[4].S_P_cov = 0.02;
  r = fit(pts, FitOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "points[4].S_P_cov");
  EXPECT_NE(r.error().message.find("correlation beyond 1"), std::string::npos);
}

// Jammed-fraction points built from 4 seeds each, every seed a binomial draw of its own.
std::vector<Point> seeded_jf_points(uint64_t seed) {
  const testing::JfTruth t;
  testing::Noise noise(seed);
  std::vector<Point> out;
  for (const Point& p : testing::jf_points(t, seed, 10)) {
    std::vector<SeedValue> seeds(4);
    for (SeedValue& s : seeds) {
      s.samples = 10;
      s.jammed_fraction = double(noise.binomial(10, testing::jf_model(t, p.phi, p.N))) / 10;
    }
    out.push_back(point_from_seeds(p, seeds));
  }
  return out;
}

TEST(FitSeeds, BootstrapResamplesSeedsAndIsReproducible) {
  const auto pts = seeded_jf_points(11);
  FitOptions o;
  o.bootstrap = 40;
  o.bootstrap_seed = 3;
  const FitResult r = fit(pts, o).value();
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NE(r.message.find("seeds resampled within each point"), std::string::npos) << r.message;
  int good = 0;
  ASSERT_EQ(std::sscanf(r.message.substr(r.message.find("bootstrap: ")).c_str(),
                        "bootstrap: %d of 40", &good),
            1);
  EXPECT_GE(good, 35);
  const ParamValue& v = param(r, "phi_J");
  ASSERT_TRUE(v.bootstrap_stderr.has_value());
  // Independent seeds: the seed bootstrap agrees with the likelihood error within its own noise.
  EXPECT_GT(*v.bootstrap_stderr, 0.5 * v.stderr_);
  EXPECT_LT(*v.bootstrap_stderr, 2.0 * v.stderr_);
  EXPECT_EQ(*param(fit(pts, o).value(), "phi_J").bootstrap_stderr, *v.bootstrap_stderr);
  // Without seeds the points are resampled, and the message says so.
  auto plain = pts;
  for (Point& p : plain) p.seeds.clear();
  const FitResult rp = fit(plain, o).value();
  EXPECT_NE(rp.message.find("points resampled: no seeds given"), std::string::npos) << rp.message;
}

}  // namespace
}  // namespace sj::fit
