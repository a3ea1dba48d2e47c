// kill -9 of the real server during a batch submission, during a result upload, and between
// upload and complete (the test acting as the worker, and a real worker behind a PhaseProxy);
// temporaries left by a crash are removed at the next start.
#include <gtest/gtest.h>

#include "tests/faults/fault_workers.hpp"

namespace sj::test {
namespace {

const std::vector<std::string> kLongLease = {"--lease-seconds", "60"};

TEST(ServerKilled, DuringABatchSubmissionTheBatchIsAllOrNothingAndTheRetryAddsNoDuplicate) {
  TempDir dir("skill-batch");
  const std::string data = dir.path + "/data";
  Server srv(data, kLongLease);
  // Large enough that the kill often lands while the server parses or commits it; the checks
  // hold whichever moment it lands at.
  json batch = json::array();
  for (int seed = 0; seed < 3000; ++seed) batch.push_back(tiny_job(seed, "batch"));
  const std::string body = json{{"jobs", batch}}.dump();
  for (int round = 0; round < 3; ++round) {
    {
      RawConn c(srv.port());
      c.send_all(request_head("POST", "/api/jobs", body.size(), "application/json") + body);
      crash_and_restart(srv, kLongLease);
    }
    Api api = srv.api();
    const int64_t total = api.get("/api/jobs?limit=1").j.value("total", -1);
    EXPECT_TRUE(total == 0 || total == 3000) << "round " << round << ": " << total << " jobs";
    auto v = store_violations(data);
    EXPECT_TRUE(v.empty()) << describe(v);
  }
  // The client did not see an answer, so it sends the batch again: every job is there once.
  Api api = srv.api();
  Reply again = api.post_raw("/api/jobs", body);
  ASSERT_EQ(again.status, 201) << again.body.substr(0, 300);
  EXPECT_EQ(api.get("/api/jobs?limit=1").j.value("total", -1), 3000);
  auto v = store_violations(data);
  EXPECT_TRUE(v.empty()) << describe(v);
}

TEST(ServerKilled, DuringAResultUploadNothingHalfWrittenStaysAndTheUploadCanBeRepeated) {
  TempDir dir("skill-upload");
  const std::string data = dir.path + "/data";
  Server srv(data, kLongLease);
  Api api = srv.api();
  const json spec = tiny_job(7, "upload");
  ASSERT_EQ(api.post("/api/jobs", spec).status, 201);
  MadeResult made = make_result(dir.path, spec, "r7");
  auto lease = claim(api, "synthetic");
  ASSERT_TRUE(lease);
  {
    RawConn c(srv.port());
    const std::string path = "/api/worker/jobs/" + std::to_string(lease->id) + "/result";
    c.send_all(request_head("PUT", path, made.bytes.size(), "application/x-hdf5", lease->lease) +
               made.bytes.substr(0, made.bytes.size() / 2));
    crash_and_restart(srv, kLongLease);
  }
  // Half a body reached a dead server: nothing was staged, so complete is refused...
  Reply early = complete(srv.port(), *lease, made.summary);
  EXPECT_EQ(early.status, 409) << early.body;
  // ...and the worker's retry of the upload and the complete go through.
  ASSERT_EQ(put_result(srv.port(), *lease, made.bytes), 204);
  Reply done = complete(srv.port(), *lease, made.summary);
  ASSERT_EQ(done.status, 200) << done.body;
  auto v = store_violations(data, {{lease->id, lease->lease}}, {.expect_no_temporaries = true});
  EXPECT_TRUE(v.empty()) << describe(v);
  EXPECT_EQ(api.get("/api/jobs/" + std::to_string(lease->id) + "/result.h5").body, made.bytes);
}

TEST(ServerKilled, BetweenUploadAndCompleteTheStagedResultSurvivesTheRestart) {
  TempDir dir("skill-staged");
  const std::string data = dir.path + "/data";
  Server srv(data, kLongLease);
  Api api = srv.api();
  const json spec = tiny_job(8, "staged");
  ASSERT_EQ(api.post("/api/jobs", spec).status, 201);
  MadeResult made = make_result(dir.path, spec, "r8");
  auto lease = claim(api, "synthetic");
  ASSERT_TRUE(lease);
  ASSERT_EQ(put_result(srv.port(), *lease, made.bytes), 204);
  crash_and_restart(srv, kLongLease);
  Reply done = complete(srv.port(), *lease, made.summary);
  ASSERT_EQ(done.status, 200) << done.body;
  auto v = store_violations(data, {{lease->id, lease->lease}}, {.expect_no_temporaries = true});
  EXPECT_TRUE(v.empty()) << describe(v);
}

// A real worker; the server dies when the worker's complete is on its way (kBefore: the
// complete never arrived) or just after the server committed it (kAfter: the answer is lost and
// the worker's retry meets a finished job). The worker must count the job as done either way.
void real_worker_complete_crash(When when, const std::string& tag) {
  TempDir dir("skill-" + tag);
  const std::string data = dir.path + "/data";
  Server srv(data, kLongLease);
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", phase_job(3)).status, 201);
  PhaseProxy proxy(srv.port());
  Server* s = &srv;
  proxy.set_rule({"POST", "/complete", when, [s] { crash_and_restart(*s, kLongLease); }});
  auto w = fault_worker(proxy.url(), "w1", dir.path + "/w1.log");
  ASSERT_TRUE(wait_until([&] { return proxy.fired(); }, 60)) << w->log();
  // The answer the worker saw to its complete (a kAfter rule's answer was lost: 502 instead).
  auto seen_answer = [&]() -> int {
    for (const auto& r : proxy.records()) {
      const bool lost = r.fired && when == When::kAfter;
      if (!lost && r.path.find("/complete") != std::string::npos && r.status != 0 && r.status != 502)
        return r.status;
    }
    return 0;
  };
  ASSERT_TRUE(wait_until([&] { return seen_answer() != 0; }, 30)) << w->log();
  w->kill(SIGTERM);
  EXPECT_EQ(w->wait_exit(20), 0) << w->log();
  EXPECT_TRUE(job_done(api, 1)) << job_record(api, 1).dump();
  EXPECT_EQ(job_record(api, 1).value("attempts", 0), 1);
  // Needs the idempotent complete (issue 12 item 2) in the kAfter case: the retry with the
  // same lease and the same staged result answers 200, not 409.
  EXPECT_EQ(seen_answer(), 200) << w->log();
  auto v = store_violations(data, accepted_completions(proxy), {.expect_no_temporaries = true});
  EXPECT_TRUE(v.empty()) << describe(v);
}

TEST(ServerKilled, RealWorkerCompleteNeverArrived) { real_worker_complete_crash(When::kBefore, "cbefore"); }

TEST(ServerKilled, RealWorkerCompleteCommittedButItsAnswerLost) {
  real_worker_complete_crash(When::kAfter, "cafter");
}

TEST(ServerKilled, TheNextStartRemovesTemporariesAndStaleStagedResultsButKeepsLiveOnes) {
  TempDir dir("skill-stray");
  const std::string data = dir.path + "/data";
  Server srv(data, kLongLease);
  Api api = srv.api();
  const json spec = tiny_job(9, "stray");
  ASSERT_EQ(api.post("/api/jobs", spec).status, 201);
  MadeResult made = make_result(dir.path, spec, "r9");
  auto lease = claim(api, "synthetic");
  ASSERT_TRUE(lease);
  ASSERT_EQ(put_result(srv.port(), *lease, made.bytes), 204);
  // What a kill -9 in the middle of BlobStore writes leaves (the server's own temporary names),
  // and a staged result of a lease that no longer exists.
  std::ofstream(data + "/results/job-1.h5.tmp") << "half";
  std::ofstream(data + "/checkpoints/job-1.h5.tmp") << "half";
  std::ofstream(data + "/results/job-1.0123456789abcdef0123456789abcdef.part") << "stale";
  crash_and_restart(srv, kLongLease);
  EXPECT_FALSE(fs::exists(data + "/results/job-1.h5.tmp"));
  EXPECT_FALSE(fs::exists(data + "/checkpoints/job-1.h5.tmp"));
  EXPECT_FALSE(fs::exists(data + "/results/job-1.0123456789abcdef0123456789abcdef.part"));
  EXPECT_TRUE(fs::exists(data + "/results/job-1." + lease->lease + ".part"));
  Reply done = complete(srv.port(), *lease, made.summary);
  ASSERT_EQ(done.status, 200) << done.body;
  auto v = store_violations(data, {{lease->id, lease->lease}}, {.expect_no_temporaries = true});
  EXPECT_TRUE(v.empty()) << describe(v);
}

// Needs the grace after start (issue 12 item 2): an outage longer than the lease must not hand
// the job of a worker that comes back to anyone else or spend an attempt. The worker is held
// (SIGSTOP) while the server comes back, so another claim surely arrives first, as it can when
// the worker is still in its backoff.
TEST(ServerKilled, AnOutageLongerThanTheLeaseDoesNotRequeueTheJobOfAWorkerThatComesBack) {
  TempDir dir("skill-outage");
  const std::string data = dir.path + "/data";
  const std::vector<std::string> lease = {"--lease-seconds", "3"};
  Server srv(data, lease);
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", phase_job(4, 6.0)).status, 201);
  PhaseProxy proxy(srv.port());
  auto w1 = fault_worker(proxy.url(), "w1", dir.path + "/w1.log");
  ASSERT_TRUE(wait_until([&] { return job_record(api, 1).value("status", "") == "running"; }, 30));
  srv.process().kill(SIGKILL);
  srv.process().wait_exit(10);
  w1->kill(SIGSTOP);
  std::this_thread::sleep_for(std::chrono::seconds(7));  // the outage: more than two leases
  srv.start(lease, srv.port());
  Api api2 = srv.api();
  Reply other = api2.post("/api/worker/claim", {{"worker", "other"}});
  EXPECT_EQ(other.status, 204) << "the job of a worker that could not be heard was handed on: "
                               << other.body;
  w1->kill(SIGCONT);
  const bool finished = wait_until([&] { return job_done(api2, 1); }, 90);
  w1->kill(SIGTERM);
  w1->wait_exit(20);
  ASSERT_TRUE(finished) << w1->log();
  EXPECT_EQ(job_record(api2, 1)["worker"], "w1") << w1->log();
  EXPECT_EQ(job_record(api2, 1).value("attempts", 0), 1);
  auto v = store_violations(data, accepted_completions(proxy));
  EXPECT_TRUE(v.empty()) << describe(v);
}

}  // namespace
}  // namespace sj::test
