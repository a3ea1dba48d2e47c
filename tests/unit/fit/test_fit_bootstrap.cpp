// Bootstrap over points: errors come out next to the covariance ones, agree with them roughly for
// well-behaved data, and are reproducible for a given seed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/unit/fit/synthetic.hpp"

namespace sj::fit {
namespace {

using testing::param;

TEST(FitBootstrap, ErrorsAgreeRoughlyWithTheCovarianceAndAreReproducible) {
  FitOptions o;
  o.model = "frictional";
  o.bootstrap = 60;
  o.bootstrap_seed = 9;
  const auto pts = testing::frictional_points(testing::FrictionalTruth{}, 4);
  const FitResult r = fit(pts, o).value();
  ASSERT_TRUE(r.converged) << r.message;
  // Resampling within each mu keeps every mu; a resample with < 3 distinct phi at one mu is
  // rightly not determined, so a few may fail.
  int good = 0;
  ASSERT_EQ(std::sscanf(r.message.substr(r.message.find("bootstrap: ")).c_str(), "bootstrap: %d of 60", &good), 1);
  EXPECT_GE(good, 50) << r.message;
  for (const char* name : {"y_phi", "y_phi_p", "B"}) {
    const ParamValue& v = param(r, name);
    ASSERT_TRUE(v.bootstrap_stderr.has_value()) << name;
    EXPECT_GT(*v.bootstrap_stderr, 0.4 * v.stderr_) << name;
    EXPECT_LT(*v.bootstrap_stderr, 2.5 * v.stderr_) << name;
  }
  const FitResult again = fit(pts, o).value();
  EXPECT_EQ(*param(again, "y_phi").bootstrap_stderr, *param(r, "y_phi").bootstrap_stderr);
  o.bootstrap_seed = 10;
  const FitResult other = fit(pts, o).value();
  EXPECT_NE(*param(other, "y_phi").bootstrap_stderr, *param(r, "y_phi").bootstrap_stderr);
}

TEST(FitBootstrap, NoBootstrapByDefault) {
  FitOptions o;
  o.model = "frictional";
  const FitResult r = fit(testing::frictional_points(testing::FrictionalTruth{}, 4), o).value();
  EXPECT_FALSE(param(r, "y_phi").bootstrap_stderr.has_value());
  EXPECT_EQ(r.message.find("bootstrap"), std::string::npos);
}

TEST(FitOptionsCheck, BadOptionsAndPointsNameTheField) {
  FitOptions o;
  o.phi_range = std::make_pair(0.9, 0.8);
  auto r = fit({}, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "phi_range");
  o = FitOptions{};
  o.model = "frictional";
  o.phi_J = 0.84;
  EXPECT_EQ(fit({}, o).error().field, "phi_J");
  std::vector<Point> pts = testing::frictional_points(testing::FrictionalTruth{}, 4);
  pts[5].S_err = -1;
  o.phi_J.reset();
  auto bad = fit(pts, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().field, "points[5].S_err");
}

}  // namespace
}  // namespace sj::fit
