// What a fit reports about itself: dof, chi2, its p-value and scaled errors; S and P of one job
// entering with their covariance; corrections to scaling; the window scan with its instability
// rule; case B's chi2(phi_J) profile.
#include <gtest/gtest.h>

#include <cmath>

#include "common/fit/chi2_tail.hpp"
#include "tests/unit/fit/synthetic.hpp"

namespace sj::fit {
namespace {

using testing::param;
using testing::ScalingDesign;
using testing::ScalingTruth;

FitOptions case_b(bool stability = true) {
  FitOptions o;
  o.model = "scaling";
  o.scaling_case = 'B';
  o.stability = stability;
  return o;
}

TEST(FitQuality, Chi2UpperTailMatchesClosedForms) {
  for (double x : {0.01, 0.5, 1.0, 3.0, 10.0, 40.0}) {
    EXPECT_NEAR(chi2_upper_tail(x, 2), std::exp(-x / 2), 1e-13 * (1 + std::exp(-x / 2))) << x;
    EXPECT_NEAR(chi2_upper_tail(x, 1), std::erfc(std::sqrt(x / 2)), 1e-12) << x;
  }
  // dof = 4: Q = e^{-x/2} (1 + x/2).
  EXPECT_NEAR(chi2_upper_tail(7.0, 4), std::exp(-3.5) * 4.5, 1e-13);
  EXPECT_NEAR(chi2_upper_tail(100.0, 100), 0.48119, 1e-4);  // mean of chi2_100: about a half
  EXPECT_EQ(chi2_upper_tail(0.0, 3), 1.0);
  EXPECT_TRUE(std::isnan(chi2_upper_tail(1.0, 0)));
  EXPECT_TRUE(std::isnan(chi2_upper_tail(NAN, 3)));
}

TEST(FitQuality, ResultCarriesDofChi2PValueAndScaledErrors) {
  const FitResult r = fit(testing::scaling_points(ScalingTruth{}, 9), case_b(false)).value();
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(r.dof, 2 * 56 - 10);
  EXPECT_DOUBLE_EQ(r.chi2_dof, r.chi2 / r.dof);
  EXPECT_NEAR(r.p_value, chi2_upper_tail(r.chi2, r.dof), 1e-15);
  EXPECT_GT(r.p_value, 0.001);
  for (const auto& [name, v] : r.params) {
    EXPECT_DOUBLE_EQ(v.stderr_scaled, v.stderr_ * std::sqrt(r.chi2_dof)) << name;
  }
  EXPECT_EQ(r.errors, "covariance");
  EXPECT_EQ(r.sp_correlation, "none");
  EXPECT_NE(r.message.find("S_P_cov unknown"), std::string::npos) << r.message;
  // A too-small error bar shows as chi2/dof >> 1, p ~ 0, and a scaled error to match.
  auto pts = testing::scaling_points(ScalingTruth{}, 9);
  for (Point& p : pts) p.S_err /= 3, p.P_err /= 3;
  const FitResult tight = fit(pts, case_b(false)).value();
  EXPECT_GT(tight.chi2_dof, 5);
  EXPECT_LT(tight.p_value, 1e-10);
  EXPECT_NEAR(param(tight, "beta").stderr_scaled, param(r, "beta").stderr_scaled,
              0.1 * param(r, "beta").stderr_scaled);
}

TEST(FitQuality, CorrelatedSAndPWithTheirCovarianceGiveCalibratedPulls) {
  // rho = 0.9 between the S and P noise of each point: treating them as independent counts the
  // shared phi_J and beta twice, and their pulls grow well beyond 1.
  const ScalingTruth t;
  double pull2_joint = 0, pull2_indep = 0;
  int n = 0;
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    ScalingDesign d;
    d.rho = 0.9;
    d.report_cov = true;
    const FitResult joint = fit(testing::scaling_points(t, d, 700 + seed), case_b(false)).value();
    d.report_cov = false;
    const FitResult indep = fit(testing::scaling_points(t, d, 700 + seed), case_b(false)).value();
    ASSERT_TRUE(joint.converged && indep.converged) << joint.message << indep.message;
    EXPECT_EQ(joint.sp_correlation, "block_covariance");
    EXPECT_EQ(indep.sp_correlation, "none");
    const double zj = (param(joint, "beta").value - t.beta) / param(joint, "beta").stderr_;
    const double zi = (param(indep, "beta").value - t.beta) / param(indep, "beta").stderr_;
    pull2_joint += zj * zj, pull2_indep += zi * zi, ++n;
  }
  const double rms_joint = std::sqrt(pull2_joint / n), rms_indep = std::sqrt(pull2_indep / n);
  EXPECT_LT(rms_joint, 1.4);
  EXPECT_GT(rms_indep, 1.4);
  EXPECT_LT(rms_joint, 0.85 * rms_indep);
}

TEST(FitQuality, ZeroCovarianceEqualsIndependentResiduals) {
  auto pts = testing::scaling_points(ScalingTruth{}, 4);
  const FitResult indep = fit(pts, case_b(false)).value();
  for (Point& p : pts) p.S_P_cov = 0;
  const FitResult joint = fit(pts, case_b(false)).value();
  EXPECT_EQ(joint.sp_correlation, "block_covariance");
  for (const char* name : {"phi_J", "beta", "y_phi", "y_phi_p"}) {
    EXPECT_NEAR(param(joint, name).value, param(indep, name).value,
                1e-6 * std::fabs(param(indep, name).value))
        << name;
    EXPECT_NEAR(param(joint, name).stderr_, param(indep, name).stderr_,
                1e-4 * param(indep, name).stderr_)
        << name;
  }
}

TEST(FitQuality, CorrectionsToScalingRemoveTheBiasTheUncorrectedFitShows) {
  const ScalingTruth t;
  ScalingDesign d;
  d.c_S = 0.5, d.c_P = 0.5, d.omega = 1.0;
  for (uint64_t seed : {801, 803}) {
    const auto pts = testing::scaling_points(t, d, seed);
    const FitResult plain = fit(pts, case_b()).value();
    FitOptions oc = case_b();
    oc.corrections = true;
    const FitResult corr = fit(pts, oc).value();
    ASSERT_TRUE(corr.converged) << corr.message;
    EXPECT_TRUE(corr.corrections);
    EXPECT_FALSE(plain.corrections);
    // Uncorrected: exponents many sigma off, a bad chi2 and flagged unstable.
    EXPECT_GT(std::fabs(param(plain, "y_phi").value - t.y_phi), 5 * param(plain, "y_phi").stderr_);
    EXPECT_GT(std::fabs(param(plain, "beta").value - t.beta), 3 * param(plain, "beta").stderr_);
    EXPECT_LT(plain.p_value, 1e-6);
    ASSERT_TRUE(plain.stability.has_value());
    EXPECT_TRUE(plain.stability->unstable);
    // Corrected: within errors, and the correction amplitudes found.
    for (const auto& [name, truth] :
         std::vector<std::pair<std::string, double>>{{"phi_J", t.phi_J},
                                                     {"beta", t.beta},
                                                     {"y_phi", t.y_phi},
                                                     {"y_phi_p", t.y_phi_p},
                                                     {"c_S", 0.5},
                                                     {"c_P", 0.5},
                                                     {"omega", 1.0}}) {
      const ParamValue& v = param(corr, name);
      EXPECT_LT(std::fabs(v.value - truth), 3 * v.stderr_)
          << seed << " " << name << " = " << v.value << " +/- " << v.stderr_;
    }
    EXPECT_GT(corr.p_value, 0.001);
  }
  // omega fixed: one parameter fewer.
  FitOptions of = case_b(false);
  of.corrections = true;
  of.correction_omega = 1.0;
  const FitResult fixed = fit(testing::scaling_points(t, d, 801), of).value();
  ASSERT_TRUE(fixed.converged) << fixed.message;
  EXPECT_TRUE(param(fixed, "omega").fixed);
  EXPECT_EQ(param(fixed, "omega").value, 1.0);
}

TEST(FitQuality, CorrectionOptionsAreChecked) {
  FitOptions o;
  o.corrections = true;  // jammed_fraction has none
  EXPECT_EQ(fit({}, o).error().field, "corrections");
  FitOptions w = case_b();
  w.correction_omega = 1.0;
  EXPECT_EQ(fit({}, w).error().field, "correction_omega");
  w.corrections = true;
  w.correction_omega = -1;
  EXPECT_EQ(fit({}, w).error().field, "correction_omega");
}

TEST(FitStability, ScanNarrowsPhiAndRateWindows) {
  const FitResult r = fit(testing::scaling_points(ScalingTruth{}, 4), case_b()).value();
  ASSERT_TRUE(r.stability.has_value());
  const auto& scan = r.stability->scan;
  ASSERT_EQ(scan.size(), 5u);
  EXPECT_EQ(scan[0].label, "full window");
  EXPECT_EQ(scan[0].n_points, 56);
  EXPECT_EQ(scan[1].label.rfind("phi: 75% of the half-width", 0), 0u) << scan[1].label;
  EXPECT_EQ(scan[2].label.rfind("phi: 50% of the half-width", 0), 0u) << scan[2].label;
  EXPECT_EQ(scan[3].label, "gamma_dot: without the highest rate 5e-05");
  EXPECT_EQ(scan[3].n_points, 48);
  EXPECT_EQ(scan[4].n_points, 32);  // gamma_dot <= 5e-6: four rates
  // The 50% window keeps 4 distinct phi: shown, but too thin for the instability rule.
  EXPECT_TRUE(scan[1].judged);
  EXPECT_FALSE(scan[2].judged);
  EXPECT_NE(scan[2].label.find("(not judged: 4 distinct phi)"), std::string::npos) << scan[2].label;
  EXPECT_TRUE(scan[3].judged);
  EXPECT_LT(scan[1].n_points, scan[0].n_points);  // the phi windows narrow
  EXPECT_LT(scan[2].n_points, scan[1].n_points);
  EXPECT_EQ(scan[4].window[0].first, "gamma_dot");
  EXPECT_EQ(scan[4].window[0].second, (std::vector<double>{5e-7, 5e-6}));
  EXPECT_EQ(scan[0].params.size(), 4u);  // phi_J, beta, y_phi, y_phi_p
  // Case A: phi_J is fixed, so it is not watched.
  FitOptions a;
  a.model = "scaling";
  a.phi_J = 0.8425;
  const FitResult ra = fit(testing::scaling_points(ScalingTruth{}, 4), a).value();
  ASSERT_TRUE(ra.stability.has_value());
  EXPECT_EQ(ra.stability->scan[0].params.size(), 3u);
  EXPECT_FALSE(ra.profile.has_value());
}

TEST(FitStability, JammedFractionScanLeavesOutTheSmallestN) {
  const FitResult r = fit(testing::jf_points(testing::JfTruth{}, 3), FitOptions{}).value();
  ASSERT_TRUE(r.stability.has_value());
  const auto& scan = r.stability->scan;
  ASSERT_EQ(scan.size(), 4u);
  EXPECT_EQ(scan[3].label, "N: without N = 1000");
  EXPECT_EQ(scan[3].n_points, 39);
  EXPECT_FALSE(r.stability->unstable);
  EXPECT_FALSE(r.profile.has_value());
}

TEST(FitStability, CleanDataIsRarelyFlaggedAndUncorrectedCorrectionsAlmostAlways) {
  const ScalingTruth t;
  ScalingDesign d;
  d.c_S = 0.5, d.c_P = 0.5;
  int clean_flagged = 0, biased_flagged = 0;
  const int n = 16;
  for (uint64_t seed = 1; seed <= n; ++seed) {
    const FitResult clean = fit(testing::scaling_points(t, 100 + seed), case_b()).value();
    const FitResult biased = fit(testing::scaling_points(t, d, 100 + seed), case_b()).value();
    ASSERT_TRUE(clean.stability && biased.stability);
    clean_flagged += clean.stability->unstable;
    biased_flagged += biased.stability->unstable;
    EXPECT_EQ(biased.stability->unstable, !biased.stability->moved.empty());
  }
  EXPECT_LE(clean_flagged, 4) << "of " << n;
  EXPECT_GE(biased_flagged, n - 2) << "of " << n;
}

TEST(FitStability, AWildThinWindowIsShownButNotJudged) {
  // Three rates in one decade (the demo's design): without the highest rate two remain, too few
  // to judge; the entry is there for the dashboard all the same.
  const FitResult r =
      fit(testing::scaling_points(ScalingTruth{}, testing::demo_design(), 3), case_b()).value();
  ASSERT_TRUE(r.stability.has_value()) << r.message;
  bool found = false;
  for (const ScanEntry& e : r.stability->scan) {
    if (e.label.rfind("gamma_dot: without the highest rate", 0) != 0) continue;
    found = true;
    EXPECT_FALSE(e.judged);
    EXPECT_NE(e.label.find("not judged: 2 rates"), std::string::npos) << e.label;
  }
  EXPECT_TRUE(found);
}

TEST(FitStability, NotConvergedFitHasNoScan) {
  std::vector<Point> pts;
  for (const Point& p : testing::scaling_points(ScalingTruth{}, 1)) {
    if (p.gamma_dot == 1e-5) pts.push_back(p);
  }
  const FitResult r = fit(pts, case_b()).value();
  EXPECT_FALSE(r.stability.has_value());
  EXPECT_NE(r.message.find("no stability scan"), std::string::npos) << r.message;
}

TEST(FitProfile, MinimumAtCaseBAndRiseOfOneAtOneSigma) {
  const FitResult r = fit(testing::scaling_points(ScalingTruth{}, 9), case_b()).value();
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_TRUE(r.profile.has_value());
  const Profile& p = *r.profile;
  ASSERT_EQ(p.phi_J.size(), 17u);
  ASSERT_EQ(p.chi2.size(), 17u);
  const double phi_J = param(r, "phi_J").value, err = param(r, "phi_J").stderr_;
  EXPECT_NEAR(p.phi_J[8], phi_J, 1e-15);
  EXPECT_NEAR(p.phi_J[0], phi_J - 4 * err, 1e-12);
  EXPECT_NEAR(p.phi_J[16], phi_J + 4 * err, 1e-12);
  size_t best = 0;
  for (size_t k = 0; k < p.chi2.size(); ++k) {
    ASSERT_TRUE(std::isfinite(p.chi2[k])) << k;
    if (p.chi2[k] < p.chi2[best]) best = k;
  }
  EXPECT_EQ(best, 8u);
  EXPECT_NEAR(p.chi2[8], r.chi2, 1e-6 * r.chi2);
  EXPECT_NEAR(p.chi2[6] - r.chi2, 1.0, 0.25);   // phi_J - 1 sigma
  EXPECT_NEAR(p.chi2[10] - r.chi2, 1.0, 0.25);  // phi_J + 1 sigma
  EXPECT_NEAR(p.chi2[0] - r.chi2, 16.0, 4.0);   // quadratic out to 4 sigma
}

}  // namespace
}  // namespace sj::fit
