// Points keyed by protocol, against a real server and a real SQLite file: two protocols at one
// state point are two rows, seeds of one protocol are one; fits use one protocol (the one with
// most points, or the one named) and say which; a job of another engine version never mixes with
// current ones; samples_effective and S_P_cov arrive from the workers' summaries.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "common/spec/job_spec.hpp"
#include "server/store/sqlite_job_store.hpp"
#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

json sl_summary(const json& spec) {
  const double S = 1e-3 * spec["phi"].get<double>() * (1 + 0.01 * spec["seed"].get<double>());
  return {{"S", S}, {"S_err", 1e-5}, {"P", 3 * S}, {"P_err", 3e-5}, {"samples", 20}};
}

json with(json j, const json& more) {
  j.update(more);
  return j;
}

std::vector<std::string> csv_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string c; std::getline(in, c, ',');) out.push_back(c);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

TEST(Protocols, TwoProtocolsAtOneStatePointAreTwoRowsAndSeedsAreOne) {
  TempDir dir("protocols");
  Server srv(dir.path + "/data", {"--fit-debounce", "100"});
  Api api = srv.api();
  json base = {
      {"phi", 0.84}, {"gamma_dot", 1e-3}, {"N", 64}, {"campaign", "p"}, {"strain_measure", 0.5}};
  json batch = json::array();
  for (int seed : {0, 1, 2}) batch.push_back(with(base, {{"seed", seed}}));
  batch.push_back(with(base, {{"seed", 0}, {"dt", 0.02}}));  // another protocol
  ASSERT_EQ(api.post("/api/jobs", {{"jobs", batch}}).status, 201);
  for (int i = 0; i < 4; ++i) ASSERT_GT(complete_next(api, srv.port(), sl_summary), 0);

  Reply pts = api.get("/api/points?campaign=p");
  ASSERT_EQ(pts.status, 200) << pts.body;
  ASSERT_EQ(pts.j["points"].size(), 2u) << pts.body;
  std::map<double, json> by_dt;
  for (const auto& p : pts.j["points"]) {
    EXPECT_EQ(p["phi"], 0.84);
    EXPECT_EQ(p["protocol"].get<std::string>().size(), 12u);
    const json& f = p["protocol_fields"];
    for (const char* k : {"phi", "gamma_dot", "mu", "N", "seed", "campaign"})
      EXPECT_FALSE(f.contains(k)) << k << " is the state point, not the protocol: " << f.dump();
    EXPECT_EQ(f["engine_version"], api.get("/api/health").j["engine_version"]);
    EXPECT_EQ(f["strain_measure"], 0.5);
    by_dt[f["dt"].get<double>()] = p;
  }
  ASSERT_EQ(by_dt.size(), 2u);
  EXPECT_EQ(by_dt[0.05]["seeds"], 3);
  EXPECT_EQ(by_dt[0.05]["seed_values"], json({0, 1, 2}));
  EXPECT_EQ(by_dt[0.02]["seeds"], 1);
  EXPECT_NE(by_dt[0.05]["protocol"], by_dt[0.02]["protocol"]);

  // ?protocol= keeps one; the CSV carries the protocol column; per=seed gives one row per job.
  const std::string id = by_dt[0.02]["protocol"];
  Reply one = api.get("/api/points?campaign=p&protocol=" + id);
  ASSERT_EQ(one.j["points"].size(), 1u);
  EXPECT_EQ(one.j["points"][0]["protocol"], id);
  auto lines = csv_lines(api.get("/api/points?campaign=p&format=csv").body);
  ASSERT_EQ(lines.size(), 3u);
  auto header = cells(lines[0]);
  const auto col = [&](const std::string& name) {
    return size_t(std::find(header.begin(), header.end(), name) - header.begin());
  };
  ASSERT_LT(col("protocol"), header.size()) << lines[0];
  ASSERT_LT(col("samples_effective"), header.size()) << lines[0];
  std::set<std::string> csv_protocols = {cells(lines[1])[col("protocol")],
                                         cells(lines[2])[col("protocol")]};
  EXPECT_EQ(csv_protocols, (std::set<std::string>{by_dt[0.05]["protocol"], id}));
  auto seed_lines = csv_lines(api.get("/api/points?campaign=p&format=csv&per=seed&protocol=" +
                                      by_dt[0.05]["protocol"].get<std::string>())
                                  .body);
  ASSERT_EQ(seed_lines.size(), 4u);
  auto seed_header = cells(seed_lines[0]);
  const size_t seed_col =
      size_t(std::find(seed_header.begin(), seed_header.end(), "seed") - seed_header.begin());
  ASSERT_LT(seed_col, seed_header.size()) << seed_lines[0];
  std::set<std::string> seeds;
  for (size_t i = 1; i < seed_lines.size(); ++i) seeds.insert(cells(seed_lines[i])[seed_col]);
  EXPECT_EQ(seeds, (std::set<std::string>{"0", "1", "2"}));
  EXPECT_EQ(api.get("/api/points?per=job&format=csv").j["field"], "per");
}

// QS jammed fractions of the finite-size-scaling form: 7 phi x 2 N under one qs.dgamma, and
// 3 points under another.
struct FitProtocols : ::testing::Test {
  TempDir dir{"fitproto"};
  std::unique_ptr<Server> srv;
  void SetUp() override {
    srv = std::make_unique<Server>(dir.path + "/data",
                                   std::vector<std::string>{"--fit-debounce", "100"});
    Api api = srv->api();
    json batch = json::array();
    for (int N : {64, 256})
      for (int k = 0; k < 7; ++k)
        batch.push_back({{"phi", 0.830 + 0.004 * k},
                         {"N", N},
                         {"method", "qs"},
                         {"seed", 0},
                         {"strain_measure", 0.01},
                         {"campaign", "fp"}});
    for (int k = 0; k < 3; ++k)
      batch.push_back({{"phi", 0.834 + 0.004 * k},
                       {"N", 64},
                       {"method", "qs"},
                       {"seed", 0},
                       {"strain_measure", 0.01},
                       {"qs", {{"dgamma", 5e-5}}},
                       {"campaign", "fp"}});
    ASSERT_EQ(api.post("/api/jobs", {{"jobs", batch}}).status, 201);
    auto summary = [](const json& spec) {
      const double phi = spec["phi"], N = spec["N"];
      const double L = std::sqrt(N * 0.6 / phi);
      const double f = 0.5 * (1 + std::tanh(((phi - 0.8425) * L + 0.01) / 0.05));
      return json{{"S", 1e-4 * f},        {"S_err", 1e-6},        {"P", 1e-3 * f}, {"P_err", 1e-5},
                  {"jammed_fraction", f}, {"jammed_samples", 40}, {"samples", 40}};
    };
    for (int i = 0; i < 17; ++i) ASSERT_GT(complete_next(api, srv->port(), summary), 0);
  }
};

TEST_F(FitProtocols, AFitUsesTheProtocolWithMostPointsOrTheNamedOneAndSaysWhich) {
  Api api = srv->api();
  json points = api.get("/api/points?campaign=fp&method=qs").j["points"];
  std::map<std::string, int> count;
  std::map<std::string, json> fields;
  for (const auto& p : points) {
    count[p["protocol"]]++;
    fields[p["protocol"]] = p["protocol_fields"];
  }
  ASSERT_EQ(count.size(), 2u);
  std::string big, small;
  for (const auto& [id, n] : count) (n == 14 ? big : small) = id;
  ASSERT_FALSE(big.empty());
  ASSERT_EQ(count[small], 3);

  Reply fit = api.post("/api/fits", {{"model", "jammed_fraction"}, {"campaign", "fp"}});
  ASSERT_EQ(fit.status, 200) << fit.body;
  EXPECT_EQ(fit.j["protocol"], big);
  EXPECT_EQ(fit.j["protocol_fields"], fields[big]);
  EXPECT_EQ(fit.j["result"]["protocol"], big);
  EXPECT_EQ(fit.j["result"]["other_protocols"], json({small}));
  EXPECT_EQ(fit.j["result"]["n_points"], 14);
  EXPECT_EQ(fit.j["jobs"].size(), 14u);
  for (const auto& p : fit.j["points"]) EXPECT_EQ(p["protocol"], big);

  Reply named = api.post("/api/fits",
                         {{"model", "jammed_fraction"}, {"campaign", "fp"}, {"protocol", small}});
  ASSERT_EQ(named.status, 200) << named.body;
  EXPECT_EQ(named.j["protocol"], small);
  EXPECT_EQ(named.j["result"]["n_points"], 3);
  EXPECT_EQ(named.j["protocol_fields"]["qs"]["dgamma"], 5e-5);
  EXPECT_EQ(named.j["request"]["protocol"], small);

  Reply unknown =
      api.post("/api/fits",
               {{"model", "jammed_fraction"}, {"campaign", "fp"}, {"protocol", "0123456789ab"}});
  EXPECT_EQ(unknown.status, 400);
  EXPECT_EQ(unknown.j["field"], "protocol") << unknown.body;
}

// A job run by an older engine, stored through the store API in the server's own SQLite file
// before the server starts, and the same spec run by today's engine: two protocols.
TEST(Protocols, JobsOfAnotherEngineVersionNeverMixWithCurrentOnes) {
  TempDir dir("engine-version");
  const std::string data = dir.path + "/data";
  fs::create_directories(data);
  const json spec_in = {{"phi", 0.85}, {"gamma_dot", 1e-3}, {"N", 64}, {"seed", 4}};
  auto parsed = spec::parse_job_spec(spec_in);
  ASSERT_TRUE(parsed);
  {
    server::SqliteStoreOptions so;
    so.path = data + "/shearjam.sqlite";
    so.engine_version = "sj-engine-0.9-old";
    server::SqliteJobStore store(so);
    server::NewJob j;
    j.key = "old-engine:" + spec::canonical_key(parsed.value());  // keys include the version
    j.spec = spec::to_json(parsed.value());
    j.phi = 0.85;
    j.gamma_dot = 1e-3;
    j.N = 64;
    j.method = "sllod";
    j.seed = 4;
    j.campaign = "ev";
    store.submit({j});
    auto lease = store.claim("old-worker");
    ASSERT_TRUE(lease);
    ASSERT_EQ(store.complete(lease->job_id, lease->token,
                             {{"S", 5.0}, {"S_err", 0.1}, {"P", 9.0}, {"P_err", 0.1}}, {}),
              server::LeaseState::kOk);
  }
  Server srv(data, {"--fit-debounce", "100"});
  Api api = srv.api();
  Reply sub = api.post("/api/jobs", with(spec_in, {{"campaign", "ev"}}));
  ASSERT_EQ(sub.status, 201) << sub.body;
  EXPECT_FALSE(sub.j["jobs"][0].value("duplicate", false)) << sub.body;
  ASSERT_GT(complete_next(api, srv.port(), sl_summary), 0);

  json points = api.get("/api/points?campaign=ev").j["points"];
  ASSERT_EQ(points.size(), 2u) << points.dump();
  std::set<std::string> versions;
  for (const auto& p : points) {
    EXPECT_EQ(p["seeds"], 1) << "one job each: never averaged together";
    versions.insert(p["protocol_fields"]["engine_version"].get<std::string>());
  }
  EXPECT_EQ(versions, (std::set<std::string>{"sj-engine-0.9-old",
                                             api.get("/api/health").j["engine_version"]}));
  EXPECT_EQ(api.get("/api/jobs/1").j["engine_version"], "sj-engine-0.9-old");
}

TEST(Protocols, PointsCarryTheEffectiveSampleCountAndTheCovarianceOfTheirSeeds) {
  TempDir dir("samples-eff");
  Server srv(dir.path + "/data", {"--fit-debounce", "100"});
  Api api = srv.api();
  json batch = json::array();
  for (int seed : {0, 1, 2})
    batch.push_back({{"phi", 0.84},
                     {"N", 64},
                     {"method", "qs"},
                     {"seed", seed},
                     {"strain_measure", 0.01},
                     {"campaign", "eff"}});
  ASSERT_EQ(api.post("/api/jobs", {{"jobs", batch}}).status, 201);
  // Seeds 0 and 1 report the new fields; seed 2 comes from an engine that does not.
  auto summary = [](const json& spec) {
    const int seed = spec["seed"];
    json s = {{"S", 1e-4},     {"S_err", 1e-5},          {"P", 1e-3},
              {"P_err", 1e-4}, {"jammed_fraction", 0.5}, {"jammed_samples", 40},
              {"samples", 40}};
    if (seed < 2) {
      s["jammed_samples_effective"] = seed == 0 ? 8.5 : 11.5;
      s["S_P_cov"] = 6e-10;
    }
    return s;
  };
  for (int i = 0; i < 3; ++i) ASSERT_GT(complete_next(api, srv.port(), summary), 0);
  json p = api.get("/api/points?campaign=eff").j["points"];
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0]["samples"], 120);
  EXPECT_DOUBLE_EQ(p[0]["samples_effective"].get<double>(), 8.5 + 11.5 + 40);
  EXPECT_TRUE(p[0]["S_P_cov"].is_null()) << "a seed without S_P_cov makes it unknown";
  auto lines = csv_lines(api.get("/api/points?campaign=eff&format=csv").body);
  ASSERT_EQ(lines.size(), 2u);
  auto header = cells(lines[0]);
  auto row = cells(lines[1]);
  const size_t c =
      size_t(std::find(header.begin(), header.end(), "samples_effective") - header.begin());
  ASSERT_LT(c, row.size()) << lines[0];
  EXPECT_EQ(row[c], "60");
}

}  // namespace
}  // namespace sj::test
