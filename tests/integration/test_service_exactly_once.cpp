// Exactly once through a real shearjam-server (and real workers): complete answers 200 again
// after its database commit failed or its reply was lost; a server outage longer than the lease
// neither requeues a job whose worker comes back nor spends an attempt; release and a lost claim
// reply hand the job back without spending one; a step of the wall clock expires no lease;
// priority, claim filters and requeue over HTTP.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "server/store/sqlite.hpp"
#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

// The worker protocol spoken directly (a synthetic worker: no engine), one lease at a time.
struct Lessee {
  int64_t id = 0;
  std::string lease;
  json claim;
};

std::optional<Lessee> claim(Api& api, const json& body = {{"worker", "synthetic"}}) {
  Reply c = api.post("/api/worker/claim", body);
  if (c.status != 200) return std::nullopt;
  return Lessee{c.j["id"].get<int64_t>(), c.j["lease"].get<std::string>(), c.j};
}

int worker_call(int port, const std::string& method, const Lessee& l, const std::string& what,
                const std::string& body, std::string* reply = nullptr) {
  httplib::Client cli("127.0.0.1", port);
  cli.set_read_timeout(30, 0);
  httplib::Headers h = {{"X-Lease", l.lease}};
  const std::string path = "/api/worker/jobs/" + std::to_string(l.id) + "/" + what;
  auto r = method == "PUT" ? cli.Put(path, h, body, "application/x-hdf5")
                           : cli.Post(path, h, body, "application/json");
  if (!r) return 0;
  if (reply) *reply = r->body;
  return r->status;
}

const std::string kComplete = json{{"summary", {{"S", 1.5}}}, {"series", json::array()}}.dump();

json job_of(Api& api, int64_t id) { return api.get("/api/jobs/" + std::to_string(id)).j; }

std::unique_ptr<Process> worker(const Server& srv, const std::string& log,
                                const std::string& name) {
  return std::make_unique<Process>(
      std::vector<std::string>{bin("worker/shearjam-worker"), "--server", srv.url(), "--name", name,
                               "--heartbeat", "0.2", "--idle-poll", "0.1"},
      log);
}

// issue 12: the staged result was renamed into place before the commit; when the commit failed
// (here SQLITE_BUSY past the busy timeout, another writer holding the lock) the retry got 409 and
// a finished result waited for the lease to expire. Now the retry finds this lease's upload in
// place by its digest and commits; a third call (a lost reply) answers 200 again.
TEST(ExactlyOnce, CompleteAnswers200AgainAfterItsCommitFailed) {
  TempDir dir("complete-retry");
  const std::string data = dir.path + "/data";
  Server srv(data);
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", tiny_job(1)).status, 201);
  auto l = claim(api);
  ASSERT_TRUE(l);
  const std::string bytes = "result bytes of lease one";
  ASSERT_EQ(worker_call(srv.port(), "PUT", *l, "result", bytes), 204);
  {
    server::Db blocker(data + "/shearjam.sqlite", 1000);
    blocker.exec("BEGIN IMMEDIATE");  // the server's commit now fails with SQLITE_BUSY
    std::string body;
    const int failed = worker_call(srv.port(), "POST", *l, "complete", kComplete, &body);
    EXPECT_EQ(failed, 500) << body;
    blocker.exec("ROLLBACK");
  }
  EXPECT_EQ(job_of(api, l->id)["status"], "running");
  std::string body;
  EXPECT_EQ(worker_call(srv.port(), "POST", *l, "complete", kComplete, &body), 200) << body;
  EXPECT_EQ(worker_call(srv.port(), "POST", *l, "complete", kComplete, &body), 200) << body;
  EXPECT_EQ(worker_call(srv.port(), "PUT", *l, "result", bytes), 204);  // a re-sent upload too
  json j = job_of(api, l->id);
  EXPECT_EQ(j["status"], "done");
  EXPECT_EQ(j["attempts"], 1);
  EXPECT_EQ(j["result"]["S"], 1.5);
  EXPECT_EQ(api.get("/api/jobs/1/result.h5").body, bytes);
  // Another lease (a forged or stale one) is still refused.
  Lessee other = *l;
  other.lease = "0123456789abcdef0123456789abcdef";
  EXPECT_EQ(worker_call(srv.port(), "POST", other, "complete", kComplete), 409);
}

// A file in place that is not this lease's upload (its digest differs) is never committed.
TEST(ExactlyOnce, CompleteWithoutItsUploadIsRefused) {
  TempDir dir("complete-no-upload");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", tiny_job(2)).status, 201);
  auto l = claim(api);
  ASSERT_TRUE(l);
  std::string body;
  EXPECT_EQ(worker_call(srv.port(), "POST", *l, "complete", kComplete, &body), 409) << body;
  EXPECT_NE(body.find("upload result.h5"), std::string::npos) << body;
  EXPECT_EQ(job_of(api, l->id)["status"], "running");
}

// A server down for longer than the lease: after the restart a claim (here the test's, first
// by construction: the worker is stopped until then) gets nothing of the running job, and the
// worker's heartbeats resume and finish it as its first attempt.
TEST(ExactlyOnce, OutageLongerThanTheLeaseRequeuesNothingAndSpendsNoAttempt) {
  TempDir dir("outage");
  Server srv(dir.path + "/data", {"--lease-seconds", "3"});
  const int port = srv.port();
  Api api = srv.api();
  json slow = {{"phi", 0.85},        {"gamma_dot", 1e-3},        {"N", 256},
               {"seed", 21},         {"strain_transient", 0.02}, {"strain_measure", 20.0},
               {"series_blocks", 40}};
  ASSERT_EQ(api.post("/api/jobs", slow).status, 201);
  auto busy = worker(srv, dir.path + "/busy.log", "busy");
  ASSERT_TRUE(wait_until([&] { return job_of(api, 1)["running"].is_object(); }, 60)) << busy->log();
  srv.process().kill(SIGKILL);
  ASSERT_EQ(srv.process().wait_exit(10), 128 + SIGKILL);
  busy->kill(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(4500));  // the outage: > one lease
  srv.start({"--lease-seconds", "3"}, port);
  Reply other = api.post("/api/worker/claim", {{"worker", "second"}});
  EXPECT_EQ(other.status, 204) << other.body;
  busy->kill(SIGCONT);
  EXPECT_TRUE(wait_until([&] { return job_of(api, 1)["status"] == "done"; }, 240))
      << job_of(api, 1).dump() << busy->log();
  json j = job_of(api, 1);
  EXPECT_EQ(j["attempts"], 1) << j.dump();
  EXPECT_EQ(j["handbacks"], 0) << j.dump();
  EXPECT_EQ(j["worker"], "busy");
  busy->kill(SIGTERM);
  EXPECT_EQ(busy->wait_exit(20), 0);
}

// A claim whose reply never reached its worker: the lease expires without a heartbeat; a real
// worker then runs the job as its first attempt.
TEST(ExactlyOnce, LostClaimReplyIsAHandBackNotAnAttempt) {
  TempDir dir("lost-claim");
  Server srv(dir.path + "/data", {"--lease-seconds", "2"});
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", tiny_job(3)).status, 201);
  ASSERT_TRUE(claim(api, {{"worker", "vanished"}}));  // and never heard from again
  ASSERT_TRUE(wait_until([&] { return job_of(api, 1)["status"] == "queued"; }, 30));
  json j = job_of(api, 1);
  EXPECT_EQ(j["attempts"], 0) << j.dump();
  EXPECT_EQ(j["handbacks"], 1) << j.dump();
  auto w = worker(srv, dir.path + "/w.log", "real");
  EXPECT_TRUE(wait_until([&] { return job_of(api, 1)["status"] == "done"; }, 60)) << w->log();
  j = job_of(api, 1);
  EXPECT_EQ(j["attempts"], 1) << j.dump();
  EXPECT_EQ(j["handbacks"], 1);
  EXPECT_EQ(j["result"]["attempt"], 1);
  w->kill(SIGTERM);
  EXPECT_EQ(w->wait_exit(20), 0);
}

// A step of the server's wall clock (two hours forward, as after an NTP correction or a resumed
// VM): with expiry on the wall clock every lease would be reaped by the next claim. The server
// runs under libfaketime with the monotonic clock left real.
TEST(ExactlyOnce, WallClockStepExpiresNoLease) {
  const std::string lib = "/usr/lib/x86_64-linux-gnu/faketime/libfaketimeMT.so.1";
  if (!fs::exists(lib)) GTEST_SKIP() << "needs libfaketime (Debian: apt-get install faketime)";
  TempDir dir("wall-step");
  const std::string rc = dir.path + "/faketime.rc";
  std::ofstream(rc) << "+0\n";
  // Only the server runs on the faked clock: the variables are set for its fork and removed
  // again however the start goes.
  const std::vector<std::pair<std::string, std::string>> env = {
      {"LD_PRELOAD", lib},
      {"FAKETIME_TIMESTAMP_FILE", rc},
      {"FAKETIME_NO_CACHE", "1"},
      {"FAKETIME_DONT_FAKE_MONOTONIC", "1"}};
  for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
  struct Unset {
    const std::vector<std::pair<std::string, std::string>>& env;
    ~Unset() {
      for (const auto& kv : env) ::unsetenv(kv.first.c_str());
    }
  };
  std::unique_ptr<Server> srv;
  {
    Unset unset{env};
    srv = std::make_unique<Server>(dir.path + "/data",
                                   std::vector<std::string>{"--lease-seconds", "30"});
  }
  Api api = srv->api();
  ASSERT_EQ(api.post("/api/jobs", tiny_job(40)).status, 201);
  auto l = claim(api);
  ASSERT_TRUE(l);
  const std::string beat = json{{"progress", 0.5}}.dump();
  ASSERT_EQ(worker_call(srv->port(), "POST", *l, "heartbeat", beat), 200);
  const double before = api.get("/api/jobs").j["now"].get<double>();
  std::ofstream(rc) << "+2h\n";
  const double after = api.get("/api/jobs").j["now"].get<double>();
  ASSERT_GT(after - before, 7000) << "the server's wall clock did not step";
  EXPECT_EQ(api.post("/api/worker/claim", {{"worker", "second"}}).status, 204);
  EXPECT_EQ(worker_call(srv->port(), "POST", *l, "heartbeat", beat), 200);
  json j = job_of(api, l->id);
  EXPECT_EQ(j["status"], "running");
  EXPECT_EQ(j["attempts"], 1);
  ASSERT_EQ(worker_call(srv->port(), "PUT", *l, "result", "bytes"), 204);
  EXPECT_EQ(worker_call(srv->port(), "POST", *l, "complete", kComplete), 200);
}

TEST(ExactlyOnce, ReleaseQueuesTheJobAtOnceWithoutSpendingAnAttempt) {
  TempDir dir("release");
  Server srv(dir.path + "/data", {"--max-attempts", "2"});
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", tiny_job(4)).status, 201);
  for (int i = 0; i < 3; ++i) {  // more hand-backs than attempts
    auto l = claim(api);
    ASSERT_TRUE(l);
    EXPECT_EQ(l->claim["attempt"], 1);
    std::string body;
    ASSERT_EQ(worker_call(srv.port(), "POST", *l, "release",
                          json{{"reason", "signal"}, {"checkpointed", true}}.dump(), &body),
              200)
        << body;
    EXPECT_EQ(json::parse(body)["status"], "queued");
    EXPECT_EQ(worker_call(srv.port(), "POST", *l, "release", json{{"reason", "signal"}}.dump()),
              409);  // the lease went with the job
  }
  json j = job_of(api, 1);
  EXPECT_EQ(j["status"], "queued");
  EXPECT_EQ(j["attempts"], 0);
  EXPECT_EQ(j["handbacks"], 3);
  auto l = claim(api);
  ASSERT_TRUE(l);
  for (const json& bad : {json{{"reason", "bored"}}, json{{"checkpointed", true}},
                          json{{"reason", "signal"}, {"checkpointed", "yes"}}}) {
    std::string body;
    EXPECT_EQ(worker_call(srv.port(), "POST", *l, "release", bad.dump(), &body), 400) << bad;
    EXPECT_TRUE(json::parse(body).contains("field")) << body;
  }
  // A real worker takes the released job and finishes it as attempt 1.
  ASSERT_EQ(worker_call(srv.port(), "POST", *l, "release", json{{"reason", "shutdown"}}.dump()),
            200);
  auto w = worker(srv, dir.path + "/w.log", "real");
  EXPECT_TRUE(wait_until([&] { return job_of(api, 1)["status"] == "done"; }, 60)) << w->log();
  EXPECT_EQ(job_of(api, 1)["attempts"], 1);
  w->kill(SIGTERM);
  EXPECT_EQ(w->wait_exit(20), 0);
}

// A checkpoint that makes libhdf5 fault (a fuzz input: job_spec, a vlen string, points into the
// global heap at a wild address) killed every worker that resumed from it, attempt after
// attempt. The worker reads checkpoints in a child process first: the child dies, the worker
// logs the checkpoint as unusable and runs the job from zero, on its first attempt.
TEST(ExactlyOnce, ACheckpointThatCrashesLibhdf5IsDroppedAndTheJobRunsFromZero) {
  TempDir dir("badckpt");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", tiny_job(5)).status, 201);
  auto l = claim(api);
  ASSERT_TRUE(l);
  std::ifstream in(
      std::string(SJ_SOURCE_DIR) + "/tests/fuzz/corpus/h5_file/checkpoint_wild_heap_reference",
      std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(bytes.empty());
  ASSERT_EQ(worker_call(srv.port(), "PUT", *l, "checkpoint", bytes), 204);
  ASSERT_EQ(worker_call(srv.port(), "POST", *l, "release",
                        json{{"reason", "signal"}, {"checkpointed", true}}.dump()),
            200);
  ASSERT_EQ(job_of(api, 1)["checkpoint"], true);
  auto w = worker(srv, dir.path + "/w.log", "w");
  ASSERT_TRUE(wait_until([&] { return job_of(api, 1).value("status", "") == "done"; }, 60))
      << job_of(api, 1).dump() << w->log();
  EXPECT_NE(w->log().find("unusable checkpoint"), std::string::npos) << w->log();
  EXPECT_NE(w->log().find("crashed on it"), std::string::npos) << w->log();
  EXPECT_EQ(w->log().find("resuming from its checkpoint"), std::string::npos) << w->log();
  EXPECT_EQ(job_of(api, 1)["attempts"], 1);
  w->kill(SIGTERM);
  EXPECT_EQ(w->wait_exit(20), 0) << w->log();
}

TEST(Queue, PriorityOrdersClaimsAndShowsInRecords) {
  TempDir dir("priority");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", tiny_job(10)).status, 201);
  Reply batch = api.post("/api/jobs", {{"jobs", {tiny_job(11), tiny_job(12)}}, {"priority", 5}});
  ASSERT_EQ(batch.status, 201) << batch.body;
  // Resubmitting job 1 with a higher priority lifts it above the others.
  Reply again = api.post("/api/jobs", {{"jobs", {tiny_job(10)}}, {"priority", 9}});
  ASSERT_EQ(again.status, 201);
  EXPECT_TRUE(again.j["jobs"][0]["duplicate"].get<bool>());
  EXPECT_EQ(job_of(api, 1)["priority"], 9);
  EXPECT_EQ(job_of(api, 2)["priority"], 5);
  EXPECT_EQ(job_of(api, 2)["handbacks"], 0);
  std::vector<int64_t> order;
  while (auto l = claim(api)) order.push_back(l->id);
  EXPECT_EQ(order, (std::vector<int64_t>{1, 2, 3}));
  // Priority is beside a batch, never inside a spec.
  json single = tiny_job(13);
  single["priority"] = 1;
  Reply bad = api.post("/api/jobs", single);
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.j["field"], "priority") << bad.body;
  for (const json& p : {json("high"), json(1.5), json(1e12)}) {
    Reply r = api.post("/api/jobs", {{"jobs", {tiny_job(14)}}, {"priority", p}});
    EXPECT_EQ(r.status, 400) << p;
    EXPECT_EQ(r.j["field"], "priority") << r.body;
  }
  Reply extra = api.post("/api/jobs", {{"jobs", {tiny_job(14)}}, {"urgent", true}});
  EXPECT_EQ(extra.status, 400);
  EXPECT_EQ(extra.j["field"], "urgent") << extra.body;
}

TEST(Queue, ClaimFiltersByEngineVersionAndCost) {
  TempDir dir("claim-filter");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  const std::string engine = api.get("/api/health").j["engine_version"];
  ASSERT_EQ(api.post("/api/jobs", tiny_job(20)).status, 201);
  // tiny_job: 16 disks, strain 0.15 at gamma_dot dt = 1e-2 x 0.05: 300 steps.
  const double cost = 16 * 300;
  EXPECT_EQ(
      api.post("/api/worker/claim", {{"worker", "w"}, {"engine_version", "0.0.0-other"}}).status,
      204);
  EXPECT_EQ(
      api.post("/api/worker/claim", {{"worker", "w"}, {"max_particle_steps", cost - 1}}).status,
      204);
  auto l = claim(api, {{"worker", "w"}, {"engine_version", engine}, {"max_particle_steps", cost}});
  ASSERT_TRUE(l);
  EXPECT_EQ(l->claim["estimated_particle_steps"], cost);
  for (const json& bad : {json{{"worker", "w"}, {"engine_version", 2}},
                          json{{"worker", "w"}, {"max_particle_steps", "many"}},
                          json{{"worker", "w"}, {"max_particle_steps", -1}}, json{{"worker", 7}}}) {
    Reply r = api.post("/api/worker/claim", bad);
    EXPECT_EQ(r.status, 400) << bad;
    EXPECT_TRUE(r.j.contains("field")) << r.body;
  }
}

TEST(Queue, RequeueRerunsAFailedJobWithItsAttemptsReset) {
  TempDir dir("requeue");
  const std::string data = dir.path + "/data";
  fs::create_directories(data);
  { std::ofstream(data + "/token") << "s3cret\n"; }
  Server srv(data, {"--token-file", data + "/token"});
  Api api = srv.api("s3cret");
  ASSERT_EQ(api.post("/api/jobs", tiny_job(30)).status, 201);
  Reply c = api.post("/api/worker/claim", {{"worker", "w"}});
  ASSERT_EQ(c.status, 200);
  httplib::Client cli("127.0.0.1", srv.port());
  httplib::Headers h = {{"X-Lease", c.j["lease"].get<std::string>()},
                        {"Authorization", "Bearer s3cret"}};
  auto f =
      cli.Post("/api/worker/jobs/1/fail", h,
               json{{"error", "non-finite position"}, {"retry", false}}.dump(), "application/json");
  ASSERT_TRUE(f && f->status == 200);
  ASSERT_EQ(job_of(api, 1)["status"], "failed");
  EXPECT_EQ(Api(srv.port()).post("/api/jobs/1/requeue", json::object()).status, 401);
  Reply r = api.post("/api/jobs/1/requeue", json::object());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.j, (json{{"id", 1}, {"status", "queued"}}));
  json j = job_of(api, 1);
  EXPECT_EQ(j["status"], "queued");
  EXPECT_EQ(j["attempts"], 0);
  EXPECT_TRUE(j["error"].is_null());
  Reply twice = api.post("/api/jobs/1/requeue", json::object());
  EXPECT_EQ(twice.status, 409) << twice.body;
  EXPECT_EQ(api.post("/api/jobs/99/requeue", json::object()).status, 404);
  ASSERT_EQ(api.post("/api/jobs/1/cancel", json::object()).status, 200);
  EXPECT_EQ(api.post("/api/jobs/1/requeue", json::object()).status, 200);
}

}  // namespace
}  // namespace sj::test
