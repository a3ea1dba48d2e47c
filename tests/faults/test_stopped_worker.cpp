// A worker stopped (SIGSTOP) for longer than its lease: the job goes to another worker, whose
// result stands; once continued, the stopped worker's late calls get 409 and it drops the job.
#include <gtest/gtest.h>

#include "tests/faults/fault_workers.hpp"

namespace sj::test {
namespace {

TEST(StoppedWorker, ItsLateCallsGet409AndTheOtherWorkersResultStands) {
  TempDir dir("stopped");
  const std::string data = dir.path + "/data";
  Server srv(data, {"--lease-seconds", "1"});
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", phase_job(5, 6.0)).status, 201);
  PhaseProxy proxy(srv.port());
  auto w1 = fault_worker(proxy.url(), "w1", dir.path + "/w1.log");
  // Stop w1 at its first heartbeat's answer: it is running the job, mid-way.
  std::string w1_lease;
  ASSERT_TRUE(wait_until(
      [&] {
        for (const auto& r : proxy.records())
          if (r.path.find("/heartbeat") != std::string::npos && r.status == 200) w1_lease = r.lease;
        return !w1_lease.empty();
      },
      60))
      << w1->log();
  w1->kill(SIGSTOP);
  auto w2 = fault_worker(proxy.url(), "w2", dir.path + "/w2.log");
  const bool finished = wait_until([&] { return job_done(api, 1); }, 90);
  const size_t seen_before_cont = proxy.records().size();
  w1->kill(SIGCONT);
  ASSERT_TRUE(finished) << w2->log();
  auto refused_after_cont = [&] {
    const auto records = proxy.records();
    for (size_t i = seen_before_cont; i < records.size(); ++i)
      if (records[i].lease == w1_lease && records[i].status == 409) return true;
    return false;
  };
  ASSERT_TRUE(wait_until(refused_after_cont, 60)) << w1->log();
  w1->kill(SIGTERM);
  w2->kill(SIGTERM);
  EXPECT_EQ(w1->wait_exit(20), 0) << w1->log();
  EXPECT_EQ(w2->wait_exit(20), 0) << w2->log();

  EXPECT_EQ(job_record(api, 1)["worker"], "w2");
  int late_409 = 0, late_ok = 0;
  const auto records = proxy.records();
  for (size_t i = seen_before_cont; i < records.size(); ++i) {
    if (records[i].lease != w1_lease) continue;
    if (records[i].status == 409) ++late_409;
    if (records[i].status >= 200 && records[i].status < 300) ++late_ok;
  }
  EXPECT_GE(late_409, 1) << "w1's calls after SIGCONT were not refused";
  EXPECT_EQ(late_ok, 0) << "a call of w1's expired lease was accepted";
  auto accepted = accepted_completions(proxy);
  ASSERT_EQ(accepted.size(), 1u);
  EXPECT_NE(accepted[0].lease, w1_lease);
  auto v = store_violations(data, accepted);
  EXPECT_TRUE(v.empty()) << describe(v);
}

}  // namespace
}  // namespace sj::test
