// The validator at the extremes of issue 9 item 4: each bound is accepted at its value and
// refused just past it, naming the field; the smallest box is refused saying why and which N.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "common/dem/packing.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/stability.hpp"
#include "common/spec/job_spec.hpp"

using nlohmann::json;
using sj::spec::parse_job_spec;

namespace {

json base() {
  return json{{"phi", 0.84},
              {"gamma_dot", 1e-5},
              {"N", 64},
              {"strain_transient", 0.1},
              {"strain_measure", 0.2}};
}

// parse_job_spec(base() + changes): ok, or the field it names.
std::string field_of(const json& changes) {
  json j = base();
  for (auto it = changes.begin(); it != changes.end(); ++it) j[it.key()] = it.value();
  auto s = parse_job_spec(j);
  return s.ok() ? "ok" : s.error().field;
}

TEST(SpecExtremes, SmallestBoxIsAcceptedAndOneRowFewerIsRefusedWithTheReason) {
  for (double phi : {0.3, 0.6, 0.84, 0.95, 0.99}) {
    const int64_t n = sj::dem::smallest_seeded_N(phi);
    EXPECT_EQ(field_of({{"phi", phi}, {"N", n}}), "ok") << phi;
    if (n == 4) continue;
    json j = base();
    j["phi"] = phi;
    j["N"] = n - 4;
    auto s = parse_job_spec(j);
    ASSERT_FALSE(s.ok()) << phi;
    EXPECT_EQ(s.error().field, "N");
    EXPECT_NE(s.error().message.find("smallest N at this phi is " + std::to_string(n)),
              std::string::npos)
        << s.error().message;
    EXPECT_NE(s.error().message.find("2 (largest diameter + neighbour-list skin)"),
              std::string::npos)
        << s.error().message;
  }
  // Known values: L^2 = (N/4) * 2.94 pi/4 / phi must reach 2.6^2.
  EXPECT_EQ(sj::dem::smallest_seeded_N(0.3), 4);
  EXPECT_EQ(sj::dem::smallest_seeded_N(0.84), 12);
  EXPECT_EQ(sj::dem::smallest_seeded_N(0.95), 12);
  EXPECT_EQ(sj::dem::smallest_seeded_N(0.5), 8);
  // --init files are checked against their own box by the engine, not here.
  json j = base();
  j["N"] = 2;
  EXPECT_TRUE(parse_job_spec(j, sj::spec::ParseOptions{.any_N = true}).ok());
}

TEST(SpecExtremes, EachRangeIsAcceptedAtItsEndsAndRefusedPast) {
  EXPECT_EQ(field_of({{"gamma_dot", 1e-8}}), "ok");
  EXPECT_EQ(field_of({{"gamma_dot", 1.0}, {"series_blocks", 4}}), "ok");
  EXPECT_EQ(field_of({{"gamma_dot", 1.0001}}), "gamma_dot");
  EXPECT_EQ(field_of({{"gamma_dot", 0.0}}), "gamma_dot");
  EXPECT_EQ(field_of({{"phi", 0.3}}), "ok");
  EXPECT_EQ(field_of({{"phi", 0.95}}), "ok");
  EXPECT_EQ(field_of({{"phi", 1.0}}), "phi");
  EXPECT_EQ(field_of({{"mu", 1e3}}), "ok");
  EXPECT_EQ(field_of({{"mu", 1000.5}}), "mu");
  EXPECT_EQ(field_of({{"N", 100000}}), "ok");
  EXPECT_EQ(field_of({{"strain_measure", 1e4}}), "ok");
  EXPECT_EQ(field_of({{"strain_measure", 1e4 + 1}}), "strain_measure");
  EXPECT_EQ(field_of({{"strain_transient", 1e4}}), "ok");
  EXPECT_EQ(field_of({{"strain_transient", 1e4 + 1}}), "strain_transient");
}

TEST(SpecExtremes, QuasiStaticRelaxationHasTheSameDtLimit) {
  sj::dem::ContactParams p;
  p.mu = 0.5;
  const double limit = sj::dem::dt_stability_limit(p);
  json j = {{"phi", 0.84}, {"N", 64}, {"method", "qs"}, {"mu", 0.5}, {"dt", limit}};
  EXPECT_TRUE(parse_job_spec(j).ok());
  j["dt"] = 1.001 * limit;
  auto s = parse_job_spec(j);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().field, "dt");
}

}  // namespace
