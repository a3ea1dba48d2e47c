// Jammed-fraction fit: recovery of the paper's parameters from binomial synthetic data, error
// calibration over seeds, a start far from the paper's values, fixed phi_J, and degenerate data.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/unit/fit/synthetic.hpp"

namespace sj::fit {
namespace {

using testing::JfTruth;
using testing::param;

FitResult run(const std::vector<Point>& pts, FitOptions o = {}) {
  o.model = "jammed_fraction";
  auto r = fit(pts, o);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().to_string());
  return r.ok() ? r.value() : FitResult{};
}

void expect_within(const FitResult& r, const std::string& name, double truth, double k = 3) {
  const ParamValue& v = param(r, name);
  ASSERT_TRUE(std::isfinite(v.stderr_)) << name;
  EXPECT_GT(v.stderr_, 0) << name;
  EXPECT_LT(std::fabs(v.value - truth), k * v.stderr_) << name << " = " << v.value << " +/- " << v.stderr_;
}

TEST(FitJammedFraction, RecoversPaperParametersWithinThreeSigma) {
  const JfTruth t;
  const FitResult r = run(testing::jf_points(t, 7, 100));
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(r.model, "jammed_fraction");
  EXPECT_EQ(r.n_points, 52);
  ASSERT_EQ(r.params.size(), 4u);
  EXPECT_EQ(r.params[0].first, "phi_J");
  EXPECT_EQ(r.params[3].first, "dx");
  expect_within(r, "phi_J", t.phi_J);
  expect_within(r, "alpha", t.alpha);
  expect_within(r, "b", t.b);
  expect_within(r, "dx", t.dx);
  EXPECT_LT(param(r, "phi_J").stderr_, 2e-4);  // the fit actually pins phi_J down
  EXPECT_EQ(r.window.at("N"), (std::vector<double>{1000, 8000}));
}

TEST(FitJammedFraction, ErrorsAreCalibratedOverNoiseSeeds) {
  const JfTruth t;
  testing::Coverage cov;
  for (uint64_t seed = 1; seed <= 150; ++seed) {
    const FitResult r = run(testing::jf_points(t, 1000 + seed, 40, {1000, 4000}, 11));
    ASSERT_TRUE(r.converged) << "seed " << seed << ": " << r.message;
    for (const char* name : {"phi_J", "alpha", "b", "dx"}) {
      cov.add(r, name, name == std::string("phi_J") ? t.phi_J
                       : name == std::string("alpha") ? t.alpha
                       : name == std::string("b")     ? t.b
                                                      : t.dx);
    }
  }
  for (const char* name : {"phi_J", "alpha", "b", "dx"}) {
    EXPECT_GE(cov.fraction(name), 0.55) << name;
    EXPECT_LE(cov.fraction(name), 0.80) << name;
  }
}

TEST(FitJammedFraction, ConvergesForATruthFarFromThePaper) {
  JfTruth t;
  t.phi_J = 0.70, t.alpha = 0.6, t.b = -0.05, t.dx = 0.3;
  const FitResult r = run(testing::jf_points(t, 3, 60));
  ASSERT_TRUE(r.converged) << r.message;
  expect_within(r, "phi_J", t.phi_J);
  expect_within(r, "alpha", t.alpha);
  expect_within(r, "b", t.b);
  expect_within(r, "dx", t.dx);
}

TEST(FitJammedFraction, FixedPhiJIsUsedAndMarked) {
  const JfTruth t;
  FitOptions o;
  o.phi_J = 0.8426;
  const FitResult r = run(testing::jf_points(t, 11), o);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(param(r, "phi_J").value, 0.8426);
  EXPECT_TRUE(param(r, "phi_J").fixed);
  EXPECT_EQ(param(r, "phi_J").stderr_, 0);
  EXPECT_FALSE(param(r, "alpha").fixed);
  EXPECT_EQ(r.covariance.count("phi_J"), 0u);

  o.phi_J_err = 1e-4;  // now propagated into the others' errors
  const FitResult rp = run(testing::jf_points(t, 11), o);
  EXPECT_DOUBLE_EQ(param(rp, "phi_J").stderr_, 1e-4);
  EXPECT_GT(param(rp, "b").stderr_, param(r, "b").stderr_);
}

TEST(FitJammedFraction, OneSystemSizeCannotDetermineAlpha) {
  const FitResult r = run(testing::jf_points(JfTruth{}, 5, 40, {4000}));
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("cannot determine alpha"), std::string::npos) << r.message;
  EXPECT_TRUE(r.params.empty());
  EXPECT_TRUE(std::isnan(r.chi2_dof));
}

TEST(FitJammedFraction, AllUnjammedCannotDeterminePhiJ) {
  std::vector<Point> pts = testing::jf_points(JfTruth{}, 5);
  for (auto& p : pts) p.jammed_fraction = 0;
  const FitResult r = run(pts);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("cannot determine phi_J: no points above phi_J"), std::string::npos) << r.message;
}

TEST(FitJammedFraction, TooFewPointsAndMissingSamplesAreReported) {
  std::vector<Point> pts = testing::jf_points(JfTruth{}, 5);
  for (size_t i = 4; i < pts.size(); ++i) pts[i].samples = 0;  // no samples: not usable
  const FitResult r = run(pts);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("only 4 usable points"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("skipped 48 points"), std::string::npos) << r.message;
}

TEST(FitJammedFraction, SharpStepIsReportedNotNaN) {
  // Every point is 0 or 1 and the steps of all sizes line up: dx is not resolved.
  std::vector<Point> pts;
  for (long long N : {1000, 4000}) {
    for (double phi : {0.83, 0.835, 0.84, 0.845, 0.85, 0.855}) {
      Point p;
      p.phi = phi, p.N = N, p.samples = 30, p.jammed_fraction = phi > 0.842 ? 1 : 0;
      pts.push_back(p);
    }
  }
  const FitResult r = run(pts);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("cannot determine"), std::string::npos) << r.message;
  for (const auto& [name, v] : r.params) EXPECT_FALSE(std::isnan(v.value)) << name;
}

}  // namespace
}  // namespace sj::fit
