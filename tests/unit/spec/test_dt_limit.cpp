// The validator's time-step limit (issue 9 item 2): dt just past dt_stability_limit is refused
// naming dt and the limit, with and without friction and for other contact constants; the limit
// itself is accepted; the default dt lies inside the limit for every mu and stiff contacts.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "common/dem/run_support.hpp"
#include "common/dem/stability.hpp"
#include "common/spec/job_spec.hpp"

using namespace sj::dem;
using nlohmann::json;

namespace {

json job(double mu, const json& contact) {
  json j = {{"phi", 0.84}, {"gamma_dot", 1e-5},       {"N", 64},
            {"mu", mu},    {"strain_transient", 0.1}, {"strain_measure", 0.2}};
  if (!contact.is_null()) j["contact"] = contact;
  return j;
}

ContactParams params_of(double mu, const json& contact) {
  ContactParams p;
  if (!contact.is_null()) p = sj::spec::parse_contact_params(contact, "contact").value();
  p.mu = mu;
  return p;
}

const json kContactVariants[] = {json(), json{{"k_n", 100.0}, {"eta_n", 5.0}, {"k_t", 50.0}},
                                 json{{"k_n", 1e4}, {"eta_n", 0.0}, {"k_t", 1e4}, {"eta_t", 0.0}},
                                 json{{"k_n", 1.0}, {"eta_n", 30.0}}};

TEST(ValidatorTimeStep, RefusesDtJustPastTheLimitNamingItAndAcceptsTheLimit) {
  for (double mu : {0.0, 0.5, 1e3}) {
    for (const json& contact : kContactVariants) {
      const ContactParams p = params_of(mu, contact);
      const double limit = dt_stability_limit(p);
      json j = job(mu, contact);
      j["dt"] = limit;
      auto at = sj::spec::parse_job_spec(j);
      ASSERT_TRUE(at.ok()) << at.error().to_string() << " " << j.dump();
      EXPECT_EQ(at.value().dt, limit);
      j["dt"] = limit * (1 + 1e-6);
      auto past = sj::spec::parse_job_spec(j);
      ASSERT_FALSE(past.ok()) << j.dump();
      EXPECT_EQ(past.error().field, "dt");
      char named[32];
      std::snprintf(named, sizeof named, "%.6g", limit);
      EXPECT_NE(past.error().message.find(named), std::string::npos) << past.error().message;
      EXPECT_EQ(past.error().message.find("with friction") != std::string::npos, mu > 0)
          << past.error().message;
      // The engine's own check agrees.
      RunConfig c = sj::spec::to_run_config(at.value());
      EXPECT_TRUE(validate_run_config(c).ok());
      c.dt = limit * (1 + 1e-6);
      EXPECT_EQ(validate_run_config(c).error().field, "dt");
    }
  }
}

TEST(ValidatorTimeStep, DefaultDtIsInsideTheLimitForEveryMuAndStiffContacts) {
  for (double mu : {0.0, 1e-3, 0.5, 1.0, 10.0, 1e3}) {
    for (const json& contact : {json(), json{{"k_n", 1e3}, {"k_t", 1e3}},
                                json{{"k_n", 1e6}, {"eta_n", 1e3}, {"k_t", 1e6}, {"eta_t", 1e3}},
                                json{{"eta_n", 1e3}, {"eta_t", 1e3}}}) {
      const ContactParams p = params_of(mu, contact);
      const double dt = sj::spec::default_dt(p), limit = dt_stability_limit(p);
      EXPECT_GT(dt, 0.0);
      EXPECT_LE(dt, limit) << "mu " << mu << " " << contact.dump();
      EXPECT_GT(dt, 0.4 * limit) << "needlessly small default, mu " << mu << " " << contact.dump();
      json j = job(mu, contact);
      j["gamma_dot"] = 1e-9;  // one block must span a step even at tiny dt
      auto s = sj::spec::parse_job_spec(j);
      ASSERT_TRUE(s.ok()) << s.error().to_string();
      EXPECT_EQ(s.value().dt, dt);
    }
  }
}

}  // namespace
