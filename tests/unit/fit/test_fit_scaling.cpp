// Critical-scaling fit of S and P: case A uses the given phi_J, case B fits it; recovery of the
// paper's case-A parameters, error calibration, derived exponents, degenerate data.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/unit/fit/synthetic.hpp"

namespace sj::fit {
namespace {

using testing::param;
using testing::ScalingTruth;

FitOptions options(char fit_case, std::optional<double> phi_J = std::nullopt) {
  FitOptions o;
  o.model = "scaling";
  o.scaling_case = fit_case;
  o.phi_J = phi_J;
  return o;
}

FitResult run(const std::vector<Point>& pts, const FitOptions& o) {
  auto r = fit(pts, o);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().to_string());
  return r.ok() ? r.value() : FitResult{};
}

std::vector<std::pair<std::string, double>> truths(const ScalingTruth& t) {
  return {{"phi_J", t.phi_J}, {"beta", t.beta}, {"y_phi", t.y_phi}, {"y_phi_p", t.y_phi_p},
          {"S0", t.S0},       {"P0", t.P0},     {"A_s", t.A_s},     {"A_p", t.A_p},
          {"B_s", t.B_s},     {"B_p", t.B_p}};
}

TEST(FitScaling, CaseAUsesTheGivenPhiJAndRecoversEveryParameter) {
  const ScalingTruth t;
  // One fixed draw (the 3-sigma tails of this 10-parameter fit hold ~1% of draws per
  // parameter; the calibration test below checks the statistics over seeds).
  const FitResult r = run(testing::scaling_points(t, 5), options('A', t.phi_J));
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(r.fit_case, "A");
  EXPECT_EQ(r.n_points, 56);
  EXPECT_EQ(param(r, "phi_J").value, t.phi_J);
  EXPECT_TRUE(param(r, "phi_J").fixed);
  EXPECT_EQ(param(r, "phi_J").stderr_, 0);
  for (const auto& [name, truth] : truths(t)) {
    if (name == "phi_J") continue;
    const ParamValue& v = param(r, name);
    ASSERT_GT(v.stderr_, 0) << name;
    EXPECT_LT(std::fabs(v.value - truth), 3 * v.stderr_) << name << " = " << v.value << " +/- " << v.stderr_;
  }
  // Derived exponents are products with errors from the covariance.
  const ParamValue& yg = param(r, "y_gamma");
  EXPECT_TRUE(yg.derived);
  EXPECT_DOUBLE_EQ(yg.value, param(r, "beta").value * param(r, "y_phi").value);
  EXPECT_GT(yg.stderr_, 0);
  EXPECT_NEAR(param(r, "y_gamma_p").value, t.beta * t.y_phi_p, 3 * param(r, "y_gamma_p").stderr_);
  EXPECT_NEAR(r.chi2_dof, 1.0, 0.4);
}

TEST(FitScaling, CaseAWithAnotherPhiJGivesAnotherFit) {
  const ScalingTruth t;
  const auto pts = testing::scaling_points(t, 4);
  const FitResult a = run(pts, options('A', t.phi_J));
  const FitResult shifted = run(pts, options('A', t.phi_J + 0.002));
  EXPECT_EQ(param(shifted, "phi_J").value, t.phi_J + 0.002);
  EXPECT_NE(param(shifted, "beta").value, param(a, "beta").value);
  EXPECT_GT(shifted.chi2_dof, a.chi2_dof);  // the wrong phi_J describes the data worse
}

TEST(FitScaling, CaseBFitsPhiJ) {
  const ScalingTruth t;
  const FitResult r = run(testing::scaling_points(t, 9), options('B'));
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(r.fit_case, "B");
  EXPECT_FALSE(param(r, "phi_J").fixed);
  for (const auto& [name, truth] : truths(t)) {
    const ParamValue& v = param(r, name);
    ASSERT_GT(v.stderr_, 0) << name;
    EXPECT_LT(std::fabs(v.value - truth), 3 * v.stderr_) << name << " = " << v.value << " +/- " << v.stderr_;
  }
  EXPECT_LT(param(r, "phi_J").stderr_, 1e-3);
}

TEST(FitScaling, CaseBErrorsAreCalibratedOverNoiseSeeds) {
  const ScalingTruth t;
  testing::Coverage cov;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    FitOptions o = options('B');
    o.stability = false;  // the fits themselves are under test here, not their scan
    const FitResult r = run(testing::scaling_points(t, 500 + seed), o);
    ASSERT_TRUE(r.converged) << "seed " << seed << ": " << r.message;
    for (const auto& [name, truth] : truths(t)) cov.add(r, name, truth);
  }
  for (const char* name : {"phi_J", "beta", "y_phi", "y_phi_p", "S0", "P0"}) {
    EXPECT_GE(cov.fraction(name), 0.52) << name;
    EXPECT_LE(cov.fraction(name), 0.84) << name;
  }
}

TEST(FitScaling, StartsFarFromThePaperStillConverge) {
  ScalingTruth t;
  t.phi_J = 0.80, t.beta = 0.3, t.y_phi = 1.5, t.y_phi_p = 0.8, t.S0 = 0.1, t.P0 = 50;
  t.A_s = 3, t.A_p = 200, t.B_s = 50, t.B_p = 5;
  std::vector<Point> pts = testing::scaling_points(t, 2);
  for (auto& p : pts) p.phi -= 0.0425;  // move the phi grid along with phi_J
  for (auto& p : pts) {
    p.S = testing::scaling_model(p.phi, p.gamma_dot, t.phi_J, t.beta, t.y_phi, t.S0, t.A_s, t.B_s);
    p.P = testing::scaling_model(p.phi, p.gamma_dot, t.phi_J, t.beta, t.y_phi_p, t.P0, t.A_p, t.B_p);
    p.S_err = 0.02 * p.S, p.P_err = 0.02 * p.P;
  }
  const FitResult r = run(pts, options('B'));
  ASSERT_TRUE(r.converged) << r.message;
  for (const auto& [name, truth] : truths(t)) {
    EXPECT_NEAR(param(r, name).value, truth, 1e-4 * std::fabs(truth)) << name;  // noise-free data
  }
}

TEST(FitScaling, CaseAWithoutPhiJIsAnErrorNamingIt) {
  auto r = fit(testing::scaling_points(ScalingTruth{}, 1), options('A'));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "phi_J");
  EXPECT_NE(r.error().message.find("--phi-j"), std::string::npos);
  auto b = fit(testing::scaling_points(ScalingTruth{}, 1), options('B', 0.84));
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().field, "phi_J");
}

TEST(FitScaling, OneShearRateCannotDetermineBeta) {
  std::vector<Point> pts;
  for (const Point& p : testing::scaling_points(ScalingTruth{}, 1)) {
    if (p.gamma_dot == 1e-5) pts.push_back(p);
  }
  const FitResult r = run(pts, options('B'));
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("cannot determine beta"), std::string::npos) << r.message;
  EXPECT_TRUE(r.params.empty());
}

TEST(FitScaling, NoPointsAbovePhiJIsReported) {
  std::vector<Point> pts;
  for (const Point& p : testing::scaling_points(ScalingTruth{}, 1)) {
    if (p.phi < 0.842) pts.push_back(p);
  }
  const FitResult a = run(pts, options('A', 0.8425));
  EXPECT_FALSE(a.converged);
  EXPECT_NE(a.message.find("no points above phi_J"), std::string::npos) << a.message;

  const FitResult b = run(pts, options('B'));
  EXPECT_FALSE(b.converged) << b.message;
  EXPECT_NE(b.message.find("cannot determine"), std::string::npos) << b.message;
  for (const auto& [name, v] : b.params) EXPECT_FALSE(std::isnan(v.value)) << name;
}

TEST(FitScaling, WindowSelectsPointsAndIsReported) {
  FitOptions o = options('A', 0.8425);
  o.gamma_dot_range = {1e-6, 2e-5};
  const FitResult r = run(testing::scaling_points(ScalingTruth{}, 3), o);
  EXPECT_EQ(r.n_points, 5 * 8);  // rates 1e-6, 2e-6, 5e-6, 1e-5, 2e-5
  EXPECT_EQ(r.window.at("gamma_dot"), (std::vector<double>{1e-6, 2e-5}));
  EXPECT_EQ(r.window.at("gamma_dot_range"), (std::vector<double>{1e-6, 2e-5}));
}

}  // namespace
}  // namespace sj::fit
