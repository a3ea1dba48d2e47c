// The public job API against a real shearjam-server process and SQLite file: idempotent
// submission, all-or-nothing batches, 400 naming each bad field, 413, token auth, concurrent
// claims, and kill -9 of the server losing nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <set>
#include <thread>

#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

TEST(ServiceApi, ResubmissionIsIdempotentAndAttachesTheNewCampaign) {
  TempDir dir("api-idem");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  Reply a = api.post("/api/jobs", tiny_job(1, "first"));
  ASSERT_EQ(a.status, 201) << a.body;
  EXPECT_FALSE(a.j["jobs"][0]["duplicate"].get<bool>());
  Reply b = api.post("/api/jobs", tiny_job(1, "second"));
  ASSERT_EQ(b.status, 201) << b.body;
  EXPECT_TRUE(b.j["jobs"][0]["duplicate"].get<bool>());
  EXPECT_EQ(b.j["jobs"][0]["id"], a.j["jobs"][0]["id"]);
  Reply c = api.post("/api/jobs", tiny_job(2, "first"));  // another seed is another job
  EXPECT_FALSE(c.j["jobs"][0]["duplicate"].get<bool>());
  Reply list = api.get("/api/jobs?campaign=second");
  EXPECT_EQ(list.j["total"], 1);
  list = api.get("/api/jobs?campaign=first");
  EXPECT_EQ(list.j["total"], 2);
  Reply one = api.get("/api/jobs/" + std::to_string(a.j["jobs"][0]["id"].get<int>()));
  EXPECT_EQ(one.j["campaigns"], json({"first", "second"}));
  EXPECT_EQ(one.j["status"], "queued");
  EXPECT_EQ(one.j["attempts"], 0);
}

TEST(ServiceApi, InvalidBatchStoresNothingAndNamesIndexAndField) {
  TempDir dir("api-batch");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  json bad = tiny_job(3);
  bad["phi"] = 1.2;
  Reply r = api.post("/api/jobs", {{"jobs", {tiny_job(1), tiny_job(2), tiny_job(4), bad}}});
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.j["field"], "jobs[3].phi") << r.body;
  EXPECT_EQ(api.get("/api/jobs").j["total"], 0);
  r = api.post("/api/jobs", {{"jobs", {tiny_job(1), tiny_job(2)}}});
  EXPECT_EQ(r.status, 201);
  EXPECT_EQ(api.get("/api/jobs").j["total"], 2);
}

TEST(ServiceApi, EveryBadFieldGets400NamingIt) {
  TempDir dir("api-fields");
  Server srv(dir.path + "/data", {"--max-n", "1000", "--max-strain", "50"});
  Api api = srv.api();
  struct Case {
    std::function<void(json&)> edit;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j.erase("phi"); }, "phi"},
      {[](json& j) { j["phi"] = 0; }, "phi"},
      {[](json& j) { j["phi"] = "dense"; }, "phi"},
      {[](json& j) { j["N"] = 18; }, "N"},
      {[](json& j) { j["N"] = 1004; }, "N"},  // over the server's --max-n
      {[](json& j) { j.erase("N"); }, "N"},
      {[](json& j) { j["N"] = 16.5; }, "N"},
      {[](json& j) { j.erase("gamma_dot"); }, "gamma_dot"},
      {[](json& j) { j["gamma_dot"] = -1e-3; }, "gamma_dot"},
      {[](json& j) { j["mu"] = -0.1; }, "mu"},
      {[](json& j) { j["method"] = "md"; }, "method"},
      {[](json& j) { j["seed"] = -1; }, "seed"},
      {[](json& j) { j["strain_measure"] = 0; }, "strain_measure"},
      {[](json& j) { j["strain_measure"] = 60; }, "strain_measure"},  // over --max-strain
      {[](json& j) { j["strain_transient"] = -1; }, "strain_transient"},
      {[](json& j) { j["dt"] = 10.0; }, "dt"},
      {[](json& j) { j["colour"] = "red"; }, "colour"},
      {[](json& j) { j["qs"] = {{"dgamma", 1e-4}}; }, "qs"},
      {[](json& j) { j["contact"] = {{"k_n", -1}}; }, "contact.k_n"},
      {[](json& j) { j["contact"] = {{"spring", 1}}; }, "contact.spring"},
      {[](json& j) { j["campaign"] = "two words"; }, "campaign"},
      {[](json& j) { j["series_blocks"] = 1; }, "series_blocks"},
  };
  for (const auto& c : cases) {
    json j = tiny_job(0);
    c.edit(j);
    Reply r = api.post("/api/jobs", j);
    EXPECT_EQ(r.status, 400) << j.dump();
    EXPECT_EQ(r.j.value("field", "?"), c.field) << j.dump() << " -> " << r.body;
    EXPECT_FALSE(r.j.value("error", "").empty());
  }
  Reply r = api.post_raw("/api/jobs", "{\"phi\": 0.8,");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(api.get("/api/jobs?status=sleeping").status, 400);
  EXPECT_EQ(api.get("/api/jobs?limit=0").j["field"], "limit");
  EXPECT_EQ(api.get("/api/points?mu=abc").j["field"], "mu");
  EXPECT_EQ(api.get("/api/jobs/12345").status, 404);
  EXPECT_EQ(api.get("/api/jobs").j["total"], 0);
}

TEST(ServiceApi, OversizedBodyAndBatchGet413) {
  TempDir dir("api-413");
  Server srv(dir.path + "/data", {"--max-body-bytes", "4096", "--max-batch", "3"});
  Api api = srv.api();
  std::string big = "{\"jobs\": [" + tiny_job(0).dump();
  for (int i = 1; i < 100; ++i) big.append(",").append(tiny_job(i).dump());
  big += "]}";
  ASSERT_GT(big.size(), 4096u);
  Reply r = api.post_raw("/api/jobs", big);
  EXPECT_EQ(r.status, 413);
  EXPECT_NE(r.j.value("error", "").find("4096"), std::string::npos) << r.body;
  r = api.post("/api/jobs", {{"jobs", {tiny_job(1), tiny_job(2), tiny_job(3), tiny_job(4)}}});
  EXPECT_EQ(r.status, 413);
  EXPECT_EQ(r.j["field"], "jobs");
  EXPECT_EQ(api.get("/api/jobs").j["total"], 0);
}

TEST(ServiceApi, TokenGuardsEveryStateChangingCall) {
  TempDir dir("api-auth");
  const std::string token_file = dir.path + "/token";
  std::ofstream(token_file) << "s3cret-token\n";
  Server srv(dir.path + "/data", {"--token-file", token_file});
  Api anon = srv.api();
  Api wrong = srv.api("nope");
  Api good = srv.api("s3cret-token");
  EXPECT_EQ(anon.post("/api/jobs", tiny_job(1)).status, 401);
  EXPECT_EQ(wrong.post("/api/jobs", tiny_job(1)).status, 401);
  EXPECT_EQ(anon.post("/api/worker/claim", {{"worker", "w"}}).status, 401);
  EXPECT_EQ(anon.post("/api/fits", {{"model", "scaling"}}).status, 401);
  EXPECT_EQ(anon.get("/api/jobs").j["total"], 0);  // reads stay open; nothing was stored
  Reply ok = good.post("/api/jobs", tiny_job(1));
  ASSERT_EQ(ok.status, 201) << ok.body;
  EXPECT_EQ(anon.post("/api/jobs/1/cancel", json::object()).status, 401);
  EXPECT_EQ(good.post("/api/jobs/1/cancel", json::object()).status, 200);
  EXPECT_EQ(anon.get("/api/jobs/1").j["status"], "cancelled");
}

TEST(ServiceApi, ConcurrentClaimsNeverHandOneJobToTwoWorkers) {
  TempDir dir("api-claims");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  json batch = json::array();
  for (int i = 0; i < 200; ++i) batch.push_back(tiny_job(i));
  ASSERT_EQ(api.post("/api/jobs", {{"jobs", batch}}).status, 201);
  std::vector<std::vector<int>> got(12);
  std::atomic<int> errors{0};
  std::vector<std::thread> threads;
  for (size_t t = 0; t < got.size(); ++t) {
    threads.emplace_back([&, t] {
      Api mine = srv.api();
      for (int k = 0; k < 1000; ++k) {  // bounded: 200 jobs in all
        Reply r = mine.post("/api/worker/claim", {{"worker", std::string("w").append(std::to_string(t))}});
        if (r.status == 204) return;
        if (r.status != 200) {
          ++errors;
          return;
        }
        got[t].push_back(r.j["id"].get<int>());
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(errors.load(), 0);
  std::multiset<int> all;
  for (const auto& g : got) all.insert(g.begin(), g.end());
  EXPECT_EQ(all.size(), 200u);
  EXPECT_EQ(std::set<int>(all.begin(), all.end()).size(), 200u);
  EXPECT_EQ(api.get("/api/jobs?status=running").j["total"], 200);
}

TEST(ServiceApi, KillNineOfTheServerLosesNoAcceptedJob) {
  TempDir dir("api-kill");
  Server srv(dir.path + "/data");
  std::map<int, std::string> expected;  // id -> status we drove it to
  {
    Api api = srv.api();
    for (int round = 0; round < 20; ++round) {
      json batch = json::array();
      for (int i = 0; i < 10; ++i) batch.push_back(tiny_job(round * 10 + i, "camp"));
      Reply r = api.post("/api/jobs", {{"jobs", batch}});
      ASSERT_EQ(r.status, 201);
      for (const auto& j : r.j["jobs"]) expected[j["id"].get<int>()] = "queued";
    }
    for (int k = 0; k < 5; ++k) {
      Reply c = api.post("/api/worker/claim", {{"worker", "w"}});
      ASSERT_EQ(c.status, 200);
      expected[c.j["id"].get<int>()] = "running";
    }
    ASSERT_EQ(api.post("/api/jobs/150/cancel", json::object()).status, 200);
    expected[150] = "cancelled";
  }
  srv.process().kill(SIGKILL);
  ASSERT_EQ(srv.process().wait_exit(10), 128 + SIGKILL);
  srv.start();
  Api api = srv.api();
  Reply all = api.get("/api/jobs?limit=1000");
  ASSERT_EQ(all.status, 200);
  EXPECT_EQ(all.j["total"], int(expected.size()));
  for (const auto& j : all.j["jobs"]) {
    EXPECT_EQ(j["status"], expected[j["id"].get<int>()]) << j.dump();
    EXPECT_EQ(j["campaigns"], json({"camp"}));
  }
}

TEST(ServiceApi, ASecondServerOnABusyPortFailsInsteadOfSharingIt) {
  TempDir a("busy-port-a"), b("busy-port-b");
  Server first(a.path);
  Process second({bin("server/shearjam-server"), "--port", std::to_string(first.port()), "--data", b.path},
                 b.path + "/server.log");
  EXPECT_EQ(second.wait_exit(20), 1) << second.log();
  EXPECT_NE(second.log().find("cannot listen"), std::string::npos) << second.log();
  EXPECT_EQ(first.api().get("/api/health").status, 200);
}

}  // namespace
}  // namespace sj::test
