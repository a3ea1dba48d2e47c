// Real server + real worker processes on loopback: a campaign end to end with two workers,
// kill -9 of a worker mid-job (lease expiry, re-claim, resume from checkpoint, same result as an
// uninterrupted run), cancel stopping a worker, and workers surviving a server restart.
#include <gtest/gtest.h>

#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

std::unique_ptr<Process> worker(const Server& srv, const std::string& log,
                                std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = {bin("worker/shearjam-worker"), "--server", srv.url(),
                                   "--heartbeat", "0.2", "--idle-poll", "0.1"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<Process>(argv, log);
}

json job_of(Api& api, int id) { return api.get("/api/jobs/" + std::to_string(id)).j; }

bool status_is(Api& api, int id, const std::string& s) {
  return job_of(api, id).value("status", "") == s;
}

// An SL job long enough to be caught mid-run (about 1.5 s on one core of the 2026 engine,
// 250000 steps of 256 disks; at 2.0 strain it finished before the kill once the engine got
// faster), still small. Checkpoints every 0.1 s make sure one exists well before it ends.
json slow_job(int64_t seed) {
  return {{"phi", 0.85},         {"gamma_dot", 1e-3},   {"N", 256},
          {"seed", seed},        {"strain_transient", 0.02}, {"strain_measure", 12.0},
          {"series_blocks", 40}, {"campaign", "slow"}};
}

TEST(ServiceWorkers, CampaignEndToEndWithTwoWorkers) {
  TempDir dir("e2e");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  json batch = json::array();
  for (int seed = 0; seed < 3; ++seed)
    for (double phi : {0.80, 0.86}) batch.push_back(tiny_job(seed, "e2e", phi));
  Reply sub = api.post("/api/jobs", {{"jobs", batch}});
  ASSERT_EQ(sub.status, 201) << sub.body;
  auto w1 = worker(srv, dir.path + "/w1.log", {"--name", "w1"});
  auto w2 = worker(srv, dir.path + "/w2.log", {"--name", "w2"});
  ASSERT_TRUE(wait_until([&] { return api.get("/api/jobs?status=done").j.value("total", 0) == 6; },
                         120))
      << api.get("/api/jobs").body << "\n" << w1->log() << "\n" << w2->log();
  for (const auto& j : api.get("/api/jobs").j["jobs"]) {
    const int id = j["id"].get<int>();
    EXPECT_TRUE(j["result"]["S"].is_number()) << j.dump();
    EXPECT_TRUE(j["result"]["P"].get<double>() > 0) << j.dump();
    EXPECT_EQ(j["attempts"], 1);
    EXPECT_TRUE(j["worker"] == "w1" || j["worker"] == "w2");
    Reply series = api.get("/api/jobs/" + std::to_string(id) + "/series");
    ASSERT_FALSE(series.j["series"].empty());
    double last = -1;
    for (const auto& row : series.j["series"]) {
      EXPECT_GT(row["strain"].get<double>(), last);
      last = row["strain"].get<double>();
    }
    Reply h5 = api.get("/api/jobs/" + std::to_string(id) + "/result.h5");
    ASSERT_EQ(h5.status, 200);
    EXPECT_EQ(h5.body.substr(0, 8), std::string("\x89HDF\r\n\x1a\n", 8));
  }
  Reply pts = api.get("/api/points?campaign=e2e");
  ASSERT_EQ(pts.j["points"].size(), 2u) << pts.body;
  for (const auto& p : pts.j["points"]) {
    EXPECT_EQ(p["seeds"], 3);
    EXPECT_GT(p["S_err"].get<double>(), 0);
  }
  Reply csv = api.get("/api/points?campaign=e2e&format=csv");
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), 3);
  // One worker may have done all six jobs before the other finished starting; a process still
  // being loaded cannot handle SIGTERM yet, so wait until both are working.
  for (auto* w : {w1.get(), w2.get()})
    ASSERT_TRUE(wait_until([&] { return w->log().find("working for") != std::string::npos; }, 30))
        << w->log();
  w1->kill(SIGTERM);
  w2->kill(SIGTERM);
  EXPECT_EQ(w1->wait_exit(20), 0) << w1->log();
  EXPECT_EQ(w2->wait_exit(20), 0) << w2->log();
}

TEST(ServiceWorkers, KilledWorkersJobResumesFromCheckpointAndMatchesAnUninterruptedRun) {
  TempDir dir("resume");
  Server srv(dir.path + "/data", {"--lease-seconds", "1.5"});
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", slow_job(7)).status, 201);
  auto a = worker(srv, dir.path + "/a.log", {"--name", "a", "--checkpoint-interval", "0.1"});
  // Streamed series and a checkpoint exist while the job is still running.
  ASSERT_TRUE(wait_until(
      [&] {
        json j = job_of(api, 1);
        return j.value("status", "") == "running" && j.value("checkpoint", false) &&
               !api.get("/api/jobs/1/series").j["series"].empty() && j["running"].is_object();
      },
      60))
      << job_of(api, 1).dump() << a->log();
  a->kill(SIGKILL);
  ASSERT_EQ(a->wait_exit(10), 128 + SIGKILL);
  const double progress_at_kill = job_of(api, 1)["progress"].get<double>();
  ASSERT_LT(progress_at_kill, 1.0) << "job finished before the kill; make slow_job longer";
  ASSERT_TRUE(wait_until([&] { return status_is(api, 1, "queued"); }, 20)) << job_of(api, 1).dump();
  auto b = worker(srv, dir.path + "/b.log", {"--name", "b", "--checkpoint-interval", "0.1"});
  ASSERT_TRUE(wait_until([&] { return status_is(api, 1, "done"); }, 120))
      << job_of(api, 1).dump() << b->log();
  json resumed = job_of(api, 1);
  EXPECT_EQ(resumed["attempts"], 2);
  EXPECT_EQ(resumed["worker"], "b");
  EXPECT_NE(b->log().find("resuming from its checkpoint"), std::string::npos) << b->log();

  // The same job, never interrupted, on a second server.
  Server ref(dir.path + "/ref");
  Api rapi = ref.api();
  ASSERT_EQ(rapi.post("/api/jobs", slow_job(7)).status, 201);
  auto c = worker(ref, dir.path + "/c.log", {"--once"});
  ASSERT_EQ(c->wait_exit(120), 0) << c->log();
  json plain = job_of(rapi, 1);
  ASSERT_EQ(plain["status"], "done");
  for (const char* k : {"S", "S_err", "P", "P_err", "S_kin", "P_kin", "z"})
    EXPECT_EQ(resumed["result"][k], plain["result"][k]) << k;
  EXPECT_EQ(api.get("/api/jobs/1/series").j["series"], rapi.get("/api/jobs/1/series").j["series"]);
  b->kill(SIGTERM);
}

TEST(ServiceWorkers, CancelStopsTheWorkerAtItsNextHeartbeat) {
  TempDir dir("cancel");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  json j = slow_job(3);
  j["strain_measure"] = 40.0;  // far longer than this test waits
  ASSERT_EQ(api.post("/api/jobs", j).status, 201);
  auto w = worker(srv, dir.path + "/w.log", {"--once"});
  ASSERT_TRUE(wait_until([&] { return job_of(api, 1)["running"].is_object(); }, 60)) << w->log();
  ASSERT_EQ(api.post("/api/jobs/1/cancel", json::object()).status, 200);
  // --once: the worker exits when its job ends; exit 1 because the job did not finish.
  EXPECT_EQ(w->wait_exit(30), 1) << w->log();
  EXPECT_NE(w->log().find("cancelled"), std::string::npos) << w->log();
  EXPECT_EQ(job_of(api, 1)["status"], "cancelled");
}

TEST(ServiceWorkers, SigtermHandsTheRunningJobBackToTheQueue) {
  TempDir dir("sigterm");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  json j = slow_job(4);
  j["strain_measure"] = 40.0;
  ASSERT_EQ(api.post("/api/jobs", j).status, 201);
  auto w = worker(srv, dir.path + "/w.log", {"--checkpoint-interval", "0.1"});
  ASSERT_TRUE(wait_until([&] { return job_of(api, 1).value("checkpoint", false); }, 60)) << w->log();
  w->kill(SIGTERM);
  EXPECT_EQ(w->wait_exit(30), 0) << w->log();
  json after = job_of(api, 1);
  EXPECT_EQ(after["status"], "queued") << after.dump();
  // Released (an infrastructure hand-back), not failed; the next worker resumes from the
  // checkpoint taken at the stop (test_service_cluster.cpp follows it to the end).
  EXPECT_NE(w->log().find("released (signal)"), std::string::npos) << w->log();
  EXPECT_TRUE(after["checkpoint"].get<bool>());
}

TEST(ServiceWorkers, WorkersReconnectAfterTheServerRestarts) {
  TempDir dir("reconnect");
  Server srv(dir.path + "/data");
  const int port = srv.port();
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", slow_job(11)).status, 201);
  auto busy = worker(srv, dir.path + "/busy.log", {"--name", "busy"});
  ASSERT_TRUE(wait_until([&] { return job_of(api, 1)["running"].is_object(); }, 60)) << busy->log();
  auto idle = worker(srv, dir.path + "/idle.log", {"--name", "idle"});
  // kill -9 mid-job: the busy worker keeps computing, the idle one backs off.
  srv.process().kill(SIGKILL);
  ASSERT_EQ(srv.process().wait_exit(10), 128 + SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // let the workers notice
  srv.start({}, port);
  ASSERT_EQ(api.post("/api/jobs", tiny_job(5)).status, 201);
  EXPECT_TRUE(wait_until([&] { return status_is(api, 1, "done") && status_is(api, 2, "done"); }, 120))
      << job_of(api, 1).dump() << busy->log() << idle->log();
  EXPECT_EQ(job_of(api, 1)["attempts"], 1);  // the lease outlived the restart
  EXPECT_EQ(job_of(api, 1)["worker"], "busy");
  busy->kill(SIGTERM);
  idle->kill(SIGTERM);
  EXPECT_EQ(busy->wait_exit(20), 0);
  EXPECT_EQ(idle->wait_exit(20), 0);
}

}  // namespace
}  // namespace sj::test
