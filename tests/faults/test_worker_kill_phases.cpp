// kill -9 of a real worker at each protocol phase (claimed, running, checkpointing, uploading,
// completing), before its request reaches the server or after the server answered it. A second
// worker then finishes the queue; nothing is lost, nothing is done twice, the files match.
#include <gtest/gtest.h>

#include "tests/faults/fault_workers.hpp"

namespace sj::test {
namespace {

struct Phase {
  const char* name;
  const char* method;
  const char* suffix;
  When when;
};

std::string phase_name(const testing::TestParamInfo<Phase>& p) { return p.param.name; }

class WorkerKilledAt : public testing::TestWithParam<Phase> {};

TEST_P(WorkerKilledAt, AnotherWorkerFinishesAndTheStoreHolds) {
  const Phase ph = GetParam();
  TempDir dir(std::string("wkill-") + ph.name);
  const std::string data = dir.path + "/data";
  Server srv(data, {"--lease-seconds", "1"});
  Api api = srv.api();
  Reply sub = api.post("/api/jobs", {{"jobs", {phase_job(1), phase_job(2)}}});
  ASSERT_EQ(sub.status, 201) << sub.body;
  PhaseProxy proxy(srv.port());
  std::unique_ptr<Process> w1 = fault_worker(proxy.url(), "w1", dir.path + "/w1.log");
  Process* victim = w1.get();
  proxy.set_rule({ph.method, ph.suffix, ph.when, [victim] {
                    victim->kill(SIGKILL);
                    victim->wait_exit(10);
                  }});
  ASSERT_TRUE(wait_until([&] { return proxy.fired(); }, 60)) << w1->log();
  ASSERT_EQ(w1->wait_exit(10), 128 + SIGKILL);

  auto w2 = fault_worker(proxy.url(), "w2", dir.path + "/w2.log");
  const bool finished = wait_until(
      [&] { return api.get("/api/jobs?status=done").j.value("total", 0) == 2; }, 90);
  w2->kill(SIGTERM);
  EXPECT_EQ(w2->wait_exit(20), 0) << w2->log();
  ASSERT_TRUE(finished) << api.get("/api/jobs").body << "\n" << w1->log() << "\n" << w2->log();

  auto accepted = accepted_completions(proxy);
  EXPECT_EQ(accepted.size(), 2u);
  auto v = store_violations(data, accepted);
  EXPECT_TRUE(v.empty()) << describe(v);
  if (std::string(ph.suffix) == "/complete" && ph.when == When::kAfter) {
    // The server took w1's complete before the kill: w2 must not run that job again.
    const int64_t first = accepted.front().job;
    EXPECT_EQ(job_record(api, first)["worker"], "w1");
  }
  if (std::string(ph.suffix) == "/checkpoint" && ph.when == When::kAfter) {
    // w1's job had no checkpoint when w1 claimed it: a download is w2 resuming from w1's.
    bool resumed = false;
    for (const auto& r : proxy.records())
      resumed |= r.method == "GET" && r.path.find("/checkpoint") != std::string::npos && r.status == 200;
    EXPECT_TRUE(resumed) << w2->log();
  }
  // A restart removes what the killed worker left half-done; the store still holds.
  crash_and_restart(srv, {"--lease-seconds", "1"});
  v = store_violations(data, accepted, {.expect_no_temporaries = true});
  EXPECT_TRUE(v.empty()) << describe(v);
}

INSTANTIATE_TEST_SUITE_P(
    Phases, WorkerKilledAt,
    testing::Values(Phase{"claimed_reply_lost", "POST", "/claim", When::kAfter},
                    Phase{"running", "POST", "/heartbeat", When::kAfter},
                    Phase{"checkpointing", "PUT", "/checkpoint", When::kBefore},
                    Phase{"checkpoint_stored", "PUT", "/checkpoint", When::kAfter},
                    Phase{"uploading", "PUT", "/result", When::kBefore},
                    Phase{"uploaded", "PUT", "/result", When::kAfter},
                    Phase{"completing", "POST", "/complete", When::kBefore},
                    Phase{"completed_reply_lost", "POST", "/complete", When::kAfter}),
    phase_name);

}  // namespace
}  // namespace sj::test
