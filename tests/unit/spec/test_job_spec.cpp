// The job-spec validator: one case per kind of bad field, each error naming the field; defaults;
// canonical form and dedupe key.
#include "common/dem/contact_params.hpp"  // parse_contact_params returns the engine's params
#include "common/spec/job_spec.hpp"

#include <gtest/gtest.h>

using nlohmann::json;
using sj::spec::parse_job_spec;

namespace {

json valid() {
  return json{{"phi", 0.84}, {"gamma_dot", 1e-5}, {"N", 64}, {"strain_transient", 0.1}, {"strain_measure", 0.2}};
}

struct BadCase {
  std::string name;
  json patch;  // merged into valid()
  std::string field;
};

class RejectsBadField : public ::testing::TestWithParam<BadCase> {};

TEST_P(RejectsBadField, ErrorNamesTheField) {
  json j = valid();
  j.merge_patch(GetParam().patch);
  auto r = parse_job_spec(j);
  ASSERT_FALSE(r.ok()) << GetParam().name;
  EXPECT_EQ(r.error().field, GetParam().field) << r.error().to_string();
  EXPECT_FALSE(r.error().message.empty());
}

INSTANTIATE_TEST_SUITE_P(
    Fields, RejectsBadField,
    ::testing::Values(
        BadCase{"unknown", {{"temperature", 1}}, "temperature"},
        BadCase{"phi missing", {{"phi", nullptr}}, "phi"},
        BadCase{"phi string", {{"phi", "0.84"}}, "phi"},
        BadCase{"phi one", {{"phi", 1.0}}, "phi"},
        BadCase{"phi zero", {{"phi", 0.0}}, "phi"},
        BadCase{"N not multiple of 4", {{"N", 66}}, "N"},
        BadCase{"N fractional", {{"N", 64.5}}, "N"},
        BadCase{"N too big", {{"N", 100000000}}, "N"},
        BadCase{"N negative", {{"N", -4}}, "N"},
        BadCase{"gamma_dot missing for sllod", {{"gamma_dot", nullptr}}, "gamma_dot"},
        BadCase{"gamma_dot negative", {{"gamma_dot", -1e-5}}, "gamma_dot"},
        BadCase{"gamma_dot bool", {{"gamma_dot", true}}, "gamma_dot"},
        BadCase{"mu negative", {{"mu", -0.1}}, "mu"},
        BadCase{"method unknown", {{"method", "langevin"}}, "method"},
        BadCase{"seed negative", {{"seed", -1}}, "seed"},
        BadCase{"seed float", {{"seed", 1.5}}, "seed"},
        BadCase{"strain_transient negative", {{"strain_transient", -1}}, "strain_transient"},
        BadCase{"strain_measure zero", {{"strain_measure", 0}}, "strain_measure"},
        BadCase{"dt zero", {{"dt", 0}}, "dt"},
        BadCase{"dt unstable", {{"dt", 0.5}}, "dt"},
        BadCase{"contact not object", {{"contact", 3}}, "contact"},
        BadCase{"contact unknown key", {{"contact", {{"k_x", 1}}}}, "contact.k_x"},
        BadCase{"contact k_n zero", {{"contact", {{"k_n", 0}}}}, "contact.k_n"},
        BadCase{"contact eta_n negative", {{"contact", {{"eta_n", -1}}}}, "contact.eta_n"},
        BadCase{"qs with sllod", {{"qs", {{"dgamma", 1e-4}}}}, "qs"},
        BadCase{"qs dgamma", {{"method", "qs"}, {"gamma_dot", nullptr}, {"qs", {{"dgamma", -1}}}}, "qs.dgamma"},
        BadCase{"qs e_th", {{"method", "qs"}, {"gamma_dot", nullptr}, {"qs", {{"e_th", 0}}}}, "qs.e_th"},
        BadCase{"qs relax", {{"method", "qs"}, {"gamma_dot", nullptr}, {"qs", {{"relax", "cg"}}}}, "qs.relax"},
        BadCase{"qs max_relax_steps", {{"method", "qs"}, {"gamma_dot", nullptr}, {"qs", {{"max_relax_steps", 0}}}}, "qs.max_relax_steps"},
        BadCase{"qs unknown", {{"method", "qs"}, {"gamma_dot", nullptr}, {"qs", {{"steps", 3}}}}, "qs.steps"},
        BadCase{"qs with gamma_dot", {{"method", "qs"}, {"gamma_dot", 1e-3}}, "gamma_dot"},
        BadCase{"campaign empty", {{"campaign", ""}}, "campaign"},
        BadCase{"campaign bad chars", {{"campaign", "a b/c"}}, "campaign"},
        BadCase{"series_blocks small", {{"series_blocks", 2}}, "series_blocks"},
        BadCase{"block shorter than a step", {{"gamma_dot", 1.0}, {"strain_measure", 1e-3}}, "series_blocks"}),
    [](const auto& info) {
      std::string n = info.param.name;
      for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return n;
    });

TEST(JobSpec, NonObjectIsRejected) {
  EXPECT_FALSE(parse_job_spec(json::array()).ok());
  EXPECT_FALSE(parse_job_spec(json(3)).ok());
}

TEST(JobSpec, DefaultsAreResolvedInTheCanonicalForm) {
  auto s = parse_job_spec(json{{"phi", 0.84}, {"gamma_dot", 1e-5}, {"N", 4000}}).value();
  EXPECT_EQ(s.mu, 0.0);
  EXPECT_EQ(s.seed, 0u);
  EXPECT_EQ(s.dt, 0.05);
  EXPECT_EQ(s.strain_transient, 1.0);
  EXPECT_EQ(s.strain_measure, 2.0);
  const json c = sj::spec::to_json(s);
  EXPECT_EQ(c["method"], "sllod");
  EXPECT_EQ(c["contact"]["k_n"], 1.0);
  EXPECT_FALSE(c.contains("qs"));
  // The canonical form parses back to the same spec.
  EXPECT_EQ(sj::spec::canonical_key(parse_job_spec(c).value()), sj::spec::canonical_key(s));
}

TEST(JobSpec, QuasiStaticDefaultsFromThePaper) {
  auto s = parse_job_spec(json{{"phi", 0.84}, {"N", 64}, {"method", "qs"}}).value();
  EXPECT_EQ(s.qs.dgamma, 1e-6);
  EXPECT_EQ(s.qs.e_th, 1e-7);
  EXPECT_EQ(s.qs.s_th, 1e-6);
  EXPECT_EQ(sj::spec::to_json(s)["qs"]["relax"], "damped");
}

TEST(JobSpec, KeyIgnoresCampaignAndSpellingButNotPhysics) {
  auto a = parse_job_spec(json{{"phi", 0.84}, {"gamma_dot", 1e-5}, {"N", 64}, {"campaign", "x"}}).value();
  auto b = parse_job_spec(json{{"N", 64.0}, {"gamma_dot", 0.00001}, {"phi", 0.840}, {"mu", 0}}).value();
  EXPECT_EQ(sj::spec::canonical_key(a), sj::spec::canonical_key(b));
  auto c = parse_job_spec(json{{"phi", 0.84}, {"gamma_dot", 1e-5}, {"N", 64}, {"seed", 1}}).value();
  EXPECT_NE(sj::spec::canonical_key(a), sj::spec::canonical_key(c));
  EXPECT_EQ(sj::spec::canonical_key(a).size(), 64u);
}

}  // namespace

TEST(JobSpec, AnyNOnlyForInitConfigurations) {
  json j = valid();
  j["N"] = 7;
  EXPECT_EQ(parse_job_spec(j).error().field, "N");
  auto s = parse_job_spec(j, sj::spec::ParseOptions{.any_N = true});
  ASSERT_TRUE(s.ok()) << s.error().to_string();
  EXPECT_EQ(s.value().N, 7);
  j["N"] = 1;
  EXPECT_EQ(parse_job_spec(j, sj::spec::ParseOptions{.any_N = true}).error().field, "N");
}

TEST(JobSpec, ContactParamsAloneNameTheirPrefix) {
  auto p = sj::spec::parse_contact_params(json{{"k_n", 2.0}}, "--contact");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p.value().k_n, 2.0);
  EXPECT_EQ(p.value().eta_n, 1.0);
  EXPECT_EQ(sj::spec::parse_contact_params(json{{"k", 2.0}}, "--contact").error().field, "--contact.k");
}
