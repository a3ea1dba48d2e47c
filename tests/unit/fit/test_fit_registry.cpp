// The model registry: one entry per model with every hook set, lookup by name, the point filter
// the server uses, the JSON the dashboard reads, and an unknown model named as an error.
#include <gtest/gtest.h>

#include <set>

#include "common/fit/registry.hpp"
#include "common/spec/fit_json.hpp"
#include "tests/unit/fit/synthetic.hpp"

namespace sj::fit {
namespace {

TEST(FitRegistry, EveryModelHasANameParamsAndEveryHook) {
  std::set<std::string> names;
  for (const ModelInfo& m : models()) {
    EXPECT_TRUE(names.insert(m.name).second) << "duplicate " << m.name;
    EXPECT_FALSE(m.param_names.empty()) << m.name;
    EXPECT_FALSE(m.summary.empty()) << m.name;
    EXPECT_TRUE(m.filter.method == "qs" || m.filter.method == "sllod") << m.name;
    EXPECT_NE(m.check_options, nullptr) << m.name;
    EXPECT_NE(m.fit, nullptr) << m.name;
    EXPECT_NE(m.stratum, nullptr) << m.name;
    EXPECT_EQ(find_model(m.name), &m);
  }
  EXPECT_EQ(names, (std::set<std::string>{"jammed_fraction", "scaling", "frictional"}));
  EXPECT_EQ(find_model("Scaling"), nullptr);
  EXPECT_EQ(find_model(""), nullptr);
  EXPECT_EQ(model_names_text(), "jammed_fraction, scaling or frictional");
}

TEST(FitRegistry, FiltersSayWhichPointsEachModelTakes) {
  const PointFilter& jf = find_model("jammed_fraction")->filter;
  EXPECT_TRUE(jf.accepts("qs", 0.0));
  EXPECT_FALSE(jf.accepts("sllod", 0.0));
  EXPECT_FALSE(jf.accepts("qs", 0.2));
  const PointFilter& sc = find_model("scaling")->filter;
  EXPECT_TRUE(sc.accepts("sllod", 0.0));
  EXPECT_FALSE(sc.accepts("sllod", 0.4));
  EXPECT_FALSE(sc.accepts("qs", 0.0));
  const PointFilter& fr = find_model("frictional")->filter;
  EXPECT_TRUE(fr.accepts("sllod", 0.4));
  EXPECT_FALSE(fr.accepts("sllod", 0.0));
  EXPECT_EQ(find_model("scaling")->cases, (std::vector<std::string>{"A", "B"}));
  EXPECT_TRUE(find_model("frictional")->cases.empty());
}

TEST(FitRegistry, UnknownModelIsAnErrorNamingTheField) {
  FitOptions o;
  o.model = "power_law";
  auto r = fit(testing::jf_points(testing::JfTruth{}, 1), o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "model");
  EXPECT_NE(r.error().message.find("power_law"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("jammed_fraction, scaling or frictional"), std::string::npos);
}

TEST(FitRegistry, DispatchReachesEachModel) {
  for (const ModelInfo& m : models()) {
    FitOptions o;
    o.model = m.name;
    o.scaling_case = 'B';
    const auto r = fit({}, o);
    ASSERT_TRUE(r.ok()) << m.name << ": " << r.error().to_string();
    EXPECT_EQ(r.value().model, m.name);
    EXPECT_FALSE(r.value().converged);
  }
}

TEST(FitRegistry, ModelsJsonListsNameParamsCasesAndFilter) {
  const nlohmann::json j = spec::models_json();
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), models().size());
  for (size_t k = 0; k < j.size(); ++k) {
    EXPECT_EQ(j[k]["name"], models()[k].name);
    EXPECT_EQ(j[k]["params"].size(), models()[k].param_names.size());
  }
  EXPECT_EQ(j[0]["filter"]["method"], "qs");
  EXPECT_EQ(j[0]["filter"]["mu"], "zero");
  EXPECT_EQ(j[1]["params"][1], "beta");
  EXPECT_EQ(j[1]["cases"], nlohmann::json::array({"A", "B"}));
  EXPECT_EQ(j[2]["filter"]["mu"], "positive");
}

}  // namespace
}  // namespace sj::fit
