// estimated_particle_steps: N times the steps the engine's block plan will take; QS times the
// assumed relaxation length of its relaxation method.
#include <gtest/gtest.h>

#include "common/spec/job_cost.hpp"
#include "common/spec/job_spec.hpp"

namespace sj::spec {
namespace {

using nlohmann::json;

JobSpec parsed(const json& j) {
  auto s = parse_job_spec(j);
  EXPECT_TRUE(s) << (s ? "" : s.error().to_string());
  return s ? s.value() : JobSpec{};
}

TEST(JobCost, SlCountsTheEnginesStepsTimesN) {
  // 0.15 strain at gamma_dot dt = 1e-2 x 0.05: 300 steps (12 blocks of 25), exactly.
  json j = {{"phi", 0.84},       {"gamma_dot", 1e-2},        {"N", 16},
            {"seed", 1},         {"strain_transient", 0.05}, {"strain_measure", 0.1},
            {"series_blocks", 8}};
  EXPECT_EQ(estimated_particle_steps(parsed(j)), 16.0 * 300);
  j["N"] = 64;
  EXPECT_EQ(estimated_particle_steps(parsed(j)), 64.0 * 300);
  j["gamma_dot"] = 1e-3;  // ten times slower shear: ten times the steps
  EXPECT_EQ(estimated_particle_steps(parsed(j)), 64.0 * 3000);
  // A transient that is not a whole number of blocks is rounded up, as the engine runs it.
  j["strain_transient"] = 0.051;
  EXPECT_EQ(estimated_particle_steps(parsed(j)), 64.0 * 3250);
}

TEST(JobCost, QsCountsShearStepsTimesTheAssumedRelaxation) {
  json j = {{"phi", 0.84},
            {"gamma_dot", 0},
            {"N", 32},
            {"seed", 1},
            {"method", "qs"},
            {"strain_transient", 0.01},
            {"strain_measure", 0.01},
            {"series_blocks", 10},
            {"qs", {{"dgamma", 1e-4}}}};
  const double shear_steps = 200;
  EXPECT_EQ(estimated_particle_steps(parsed(j)), 32 * shear_steps * kAssumedDampedRelaxSteps);
  j["qs"]["relax"] = "fire";
  EXPECT_EQ(estimated_particle_steps(parsed(j)), 32 * shear_steps * kAssumedFireRelaxSteps);
}

// The JSON form (used by the store's migration on stored specs): nullopt for a spec that no
// longer parses.
TEST(JobCost, JsonSpecsThatDoNotParseHaveNoEstimate) {
  json j = {{"phi", 0.84},       {"gamma_dot", 1e-2},        {"N", 16},
            {"seed", 1},         {"strain_transient", 0.05}, {"strain_measure", 0.1},
            {"series_blocks", 8}};
  EXPECT_EQ(estimated_particle_steps_json(j), 16.0 * 300);
  j["retired_field"] = 1;
  EXPECT_FALSE(estimated_particle_steps_json(j));
  EXPECT_FALSE(estimated_particle_steps_json(json::parse("not json", nullptr, false)));
}

}  // namespace
}  // namespace sj::spec
