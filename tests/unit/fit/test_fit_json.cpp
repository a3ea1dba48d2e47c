// Fit result JSON (spec/interfaces.md): keys, fixed/derived marks, covariance, and null where a
// value is not determined (never NaN).
#include <gtest/gtest.h>

#include <cmath>

#include "common/spec/fit_json.hpp"
#include "tests/unit/fit/synthetic.hpp"

namespace sj::fit {
namespace {

TEST(FitJson, ScalingCaseAHasTheInterfaceShape) {
  FitOptions o;
  o.model = "scaling";
  o.phi_J = 0.8425;
  const auto j = spec::to_json(fit(testing::scaling_points(testing::ScalingTruth{}, 2), o).value());
  EXPECT_EQ(j["model"], "scaling");
  EXPECT_EQ(j["case"], "A");
  for (const char* name : {"phi_J", "beta", "y_phi", "y_phi_p", "S0", "P0", "A_s", "A_p", "B_s", "B_p",
                           "y_gamma", "y_gamma_p"}) {
    ASSERT_TRUE(j["params"].contains(name)) << name;
    EXPECT_TRUE(j["params"][name]["value"].is_number()) << name;
    EXPECT_TRUE(j["params"][name]["stderr"].is_number()) << name;
  }
  EXPECT_EQ(j["params"]["phi_J"]["fixed"], true);
  EXPECT_EQ(j["params"]["phi_J"]["value"], 0.8425);
  EXPECT_EQ(j["params"]["y_gamma"]["derived"], true);
  EXPECT_FALSE(j["params"]["beta"].contains("fixed"));
  EXPECT_TRUE(j["covariance"]["beta"]["y_phi"].is_number());
  EXPECT_FALSE(j["covariance"].contains("phi_J"));
  EXPECT_EQ(j["n_points"], 56);
  EXPECT_EQ(j["converged"], true);
  EXPECT_TRUE(j["chi2_dof"].is_number());
  EXPECT_EQ(j["window"]["phi"].size(), 2u);
  EXPECT_EQ(j["param_order"][0], "phi_J");
  EXPECT_EQ(j["param_order"][11], "y_gamma_p");
}

TEST(FitJson, QualityStabilityAndProfileFields) {
  FitOptions o;
  o.model = "scaling";
  o.scaling_case = 'B';
  auto pts = testing::scaling_points(testing::ScalingTruth{}, 2);
  for (Point& p : pts) p.S_P_cov = 0.3 * p.S_err * p.P_err;
  const auto j = spec::to_json(fit(pts, o).value());
  EXPECT_EQ(j["dof"], 2 * 56 - 10);
  EXPECT_TRUE(j["chi2"].is_number());
  EXPECT_TRUE(j["p_value"].is_number());
  EXPECT_DOUBLE_EQ(
      j["params"]["beta"]["stderr_scaled"].get<double>(),
      j["params"]["beta"]["stderr"].get<double>() * std::sqrt(j["chi2_dof"].get<double>()));
  EXPECT_EQ(j["errors"], "covariance");
  EXPECT_EQ(j["sp_correlation"], "block_covariance");
  EXPECT_EQ(j["corrections"], false);
  const auto& st = j["stability"];
  ASSERT_TRUE(st["scan"].is_array());
  EXPECT_EQ(st["scan"][0]["label"], "full window");
  EXPECT_TRUE(st["scan"][1]["window"]["phi"].is_array());
  EXPECT_TRUE(st["scan"][1]["params"]["beta"]["value"].is_number());
  EXPECT_TRUE(st["scan"][1]["params"]["beta"]["stderr"].is_number());
  EXPECT_TRUE(st["scan"][1]["converged"].is_boolean());
  EXPECT_TRUE(st["scan"][1]["n_points"].is_number_integer());
  EXPECT_TRUE(st["unstable"].is_boolean());
  EXPECT_TRUE(st["moved"].is_array());
  EXPECT_EQ(j["profile"]["phi_J"].size(), 17u);
  EXPECT_EQ(j["profile"]["chi2"].size(), 17u);
  // The jammed fraction has no S/P correlation field and no profile; the bootstrap says so.
  FitOptions jf;
  jf.bootstrap = 10;
  const auto k = spec::to_json(fit(testing::jf_points(testing::JfTruth{}, 1), jf).value());
  EXPECT_FALSE(k.contains("sp_correlation"));
  EXPECT_FALSE(k.contains("profile"));
  EXPECT_EQ(k["errors"], "bootstrap");
  EXPECT_TRUE(k["stability"]["scan"].is_array());
}

TEST(FitJson, CannotDetermineGivesNullNotNaN) {
  FitOptions o;
  const auto r = fit(testing::jf_points(testing::JfTruth{}, 1, 40, {4000}), o).value();
  const auto j = spec::to_json(r);
  EXPECT_TRUE(j["chi2_dof"].is_null());
  EXPECT_EQ(j["converged"], false);
  EXPECT_TRUE(j["case"].is_null());
  EXPECT_TRUE(j["p_value"].is_null());
  EXPECT_TRUE(j["chi2"].is_null());
  EXPECT_EQ(j["dof"], 0);
  EXPECT_FALSE(j.contains("stability"));
  EXPECT_NE(j["message"].get<std::string>().find("cannot determine"), std::string::npos);
  EXPECT_EQ(j.dump().find("NaN"), std::string::npos);

  FitResult hand;
  hand.params.push_back({"x", ParamValue{1.0, NAN, NAN, false, false, std::nullopt}});
  EXPECT_TRUE(spec::to_json(hand)["params"]["x"]["stderr"].is_null());
}

TEST(FitJson, PointMissingValuesAreNull) {
  Point p;
  p.phi = 0.84, p.S = NAN;
  const auto j = spec::to_json(p);
  EXPECT_EQ(j["phi"], 0.84);
  EXPECT_TRUE(j["S"].is_null());
  EXPECT_EQ(j["samples"], 0);
  EXPECT_TRUE(j["samples_effective"].is_null());
  EXPECT_TRUE(j["S_P_cov"].is_null());
  EXPECT_FALSE(j.contains("seeds"));
  SeedValue s;
  s.S = 1, s.S_err = 0.1, s.samples = 7, s.samples_effective = 2.5;
  const auto k = spec::to_json(point_from_seeds(p, {s, s}));
  ASSERT_EQ(k["seeds"].size(), 2u);
  EXPECT_EQ(k["seeds"][1]["samples_effective"], 2.5);
  EXPECT_TRUE(k["seeds"][0]["P"].is_null());
  EXPECT_EQ(k["samples"], 14);
  EXPECT_EQ(k["samples_effective"], 5.0);
}

}  // namespace
}  // namespace sj::fit
