// Frictional scaling fit over all mu at once: recovery of the paper's values, error calibration,
// parameter names from the mu text, and data that cannot determine a mu's phi_S.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/unit/fit/synthetic.hpp"

namespace sj::fit {
namespace {

using testing::FrictionalTruth;
using testing::param;

FitResult run(const std::vector<Point>& pts) {
  FitOptions o;
  o.model = "frictional";
  auto r = fit(pts, o);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().to_string());
  return r.ok() ? r.value() : FitResult{};
}

std::vector<std::pair<std::string, double>> truths(const FrictionalTruth& t) {
  std::vector<std::pair<std::string, double>> out = {
      {"y_phi", t.y_phi}, {"y_phi_p", t.y_phi_p}, {"B", t.B}};
  const char* labels[] = {"0.2", "0.4", "0.8", "2"};
  for (size_t m = 0; m < t.mu.size(); ++m) {
    out.push_back({std::string("phi_S@") + labels[m], t.phi_S[m]});
    out.push_back({std::string("A@") + labels[m], t.A[m]});
  }
  return out;
}

TEST(FitFrictional, RecoversThePaperValuesWithinThreeSigma) {
  const FrictionalTruth t;
  const FitResult r = run(testing::frictional_points(t, 3));
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_EQ(r.params.size(), 3u + 2 * 4);
  EXPECT_EQ(r.params[0].first, "y_phi");
  EXPECT_EQ(r.params[3].first, "phi_S@0.2");
  EXPECT_EQ(r.params[4].first, "A@0.2");
  EXPECT_EQ(r.params[9].first, "phi_S@2");  // %g of mu when no text was read
  for (const auto& [name, truth] : truths(t)) {
    const ParamValue& v = param(r, name);
    ASSERT_GT(v.stderr_, 0) << name;
    EXPECT_LT(std::fabs(v.value - truth), 3 * v.stderr_) << name << " = " << v.value << " +/- " << v.stderr_;
  }
  EXPECT_EQ(r.window.at("mu"), (std::vector<double>{0.2, 2.0}));
}

TEST(FitFrictional, ErrorsAreCalibratedOverNoiseSeeds) {
  const FrictionalTruth t;
  testing::Coverage cov;
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    const FitResult r = run(testing::frictional_points(t, 300 + seed));
    ASSERT_TRUE(r.converged) << "seed " << seed << ": " << r.message;
    for (const auto& [name, truth] : truths(t)) cov.add(r, name, truth);
  }
  for (const auto& [name, truth] : truths(t)) {
    EXPECT_GE(cov.fraction(name), 0.55) << name;
    EXPECT_LE(cov.fraction(name), 0.82) << name;
  }
}

TEST(FitFrictional, NamesKeepTheMuTextOfTheData) {
  std::vector<Point> pts = testing::frictional_points(FrictionalTruth{}, 1);
  for (auto& p : pts) p.mu_text = p.mu == 0.2 ? "0.20" : p.mu == 2.0 ? "2.0" : "";
  const FitResult r = run(pts);
  EXPECT_EQ(r.params[3].first, "phi_S@0.20");
  EXPECT_EQ(r.params[5].first, "phi_S@0.4");
  EXPECT_EQ(r.params[9].first, "phi_S@2.0");
  EXPECT_EQ(r.params[10].first, "A@2.0");
}

TEST(FitFrictional, FarFromThePaperStillConverges) {
  FrictionalTruth t;
  t.mu = {0.1, 1.0};
  t.phi_S = {0.70, 0.60};
  t.A = {5.0, 0.01};
  t.B = 30, t.y_phi = 2.0, t.y_phi_p = 0.5;
  const FitResult r = run(testing::frictional_points(t, 8));
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_LT(std::fabs(param(r, "phi_S@1").value - 0.60), 3 * param(r, "phi_S@1").stderr_);
  EXPECT_LT(std::fabs(param(r, "y_phi").value - 2.0), 3 * param(r, "y_phi").stderr_);
  EXPECT_LT(std::fabs(param(r, "y_phi_p").value - 0.5), 3 * param(r, "y_phi_p").stderr_);
}

TEST(FitFrictional, TooFewPointsAtOneMuCannotDetermineIt) {
  std::vector<Point> pts;
  int kept_04 = 0;
  for (const Point& p : testing::frictional_points(FrictionalTruth{}, 1)) {
    if (p.mu == 0.4 && kept_04++ >= 2) continue;
    pts.push_back(p);
  }
  const FitResult r = run(pts);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("cannot determine phi_S@0.4, A@0.4"), std::string::npos) << r.message;
}

TEST(FitFrictional, SeveralShearRatesAreRefused) {
  std::vector<Point> pts = testing::frictional_points(FrictionalTruth{}, 1);
  pts[0].gamma_dot = 1e-5;
  const FitResult r = run(pts);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("--gamma-dot-range"), std::string::npos) << r.message;
}

TEST(FitFrictional, APointBelowPhiSIsExcludedAndReported) {
  // A low-phi point at mu = 0.2 that does not follow the power law (as below phi_S at finite rate).
  std::vector<Point> pts = testing::frictional_points(FrictionalTruth{}, 1);
  Point low = pts[0];
  low.phi = 0.812;
  pts.push_back(low);
  const FitResult r = run(pts);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NE(r.message.find("excluded as below phi_S"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("phi = 0.812 at mu = 0.2"), std::string::npos) << r.message;
  EXPECT_EQ(r.n_points, 24);
  const ParamValue& phi_S = param(r, "phi_S@0.2");
  EXPECT_LT(std::fabs(phi_S.value - 0.82), 3 * phi_S.stderr_) << phi_S.value;
}

TEST(FitFrictional, PointsThatFollowTheLawAreNeverExcluded) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const FitResult r = run(testing::frictional_points(FrictionalTruth{}, seed));
    EXPECT_EQ(r.message.find("excluded"), std::string::npos) << r.message;
    EXPECT_EQ(r.n_points, 24);
  }
}

}  // namespace
}  // namespace sj::fit
