// The engine's thread team (thread_team.hpp): every part of every job runs exactly once, on the
// thread the contract names, whether the helpers were spinning or asleep, and callers on two
// threads take turns.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "common/dem/thread_team.hpp"

using sj::dem::run_parts;
using sj::dem::ThreadTeam;

namespace {

TEST(ThreadTeam, EveryPartRunsOnceOnThreadTModSize) {
  for (int size : {1, 2, 3}) {
    ThreadTeam team(size);
    ASSERT_EQ(team.size(), size);
    for (int parts : {1, 2, 3, 7, 64}) {
      std::vector<int> runs(parts, 0);
      std::vector<std::thread::id> who(parts);
      team.run(parts, [&](int t) {
        ++runs[t];  // each t is one thread's: no race
        who[t] = std::this_thread::get_id();
      });
      for (int t = 0; t < parts; ++t) {
        EXPECT_EQ(runs[t], 1) << size << " threads, part " << t << " of " << parts;
        EXPECT_EQ(who[t], who[t % size]) << "part " << t << " left its thread";
      }
      EXPECT_EQ(who[0], std::this_thread::get_id()) << "part 0 is the caller's";
      if (size > 1 && parts > 1) {
        EXPECT_NE(who[1], who[0]) << "part 1 must run on a helper";
      }
    }
  }
}

TEST(ThreadTeam, ManyJobsInARowLoseAndRepeatNone) {
  ThreadTeam team(2);
  std::vector<int64_t> sum(2, 0);
  const int jobs = 20000;
  for (int k = 0; k < jobs; ++k) team.run(2, [&](int t) { sum[t] += k; });
  const int64_t expected = int64_t(jobs) * (jobs - 1) / 2;
  EXPECT_EQ(sum[0], expected);
  EXPECT_EQ(sum[1], expected);
}

TEST(ThreadTeam, SleepingHelpersWakeForTheNextJob) {
  ThreadTeam team(3);
  for (int k = 0; k < 5; ++k) {
    // Long past the spin budget: the helpers are blocked in the wait when the job comes.
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    std::atomic<int> ran{0};
    team.run(3, [&](int) { ran.fetch_add(1); });
    EXPECT_EQ(ran.load(), 3) << "job " << k;
  }
}

TEST(ThreadTeam, CallersOnTwoThreadsTakeTurns) {
  ThreadTeam team(2);
  std::atomic<int64_t> total{0};
  std::atomic<int> inside{0}, overlap{0};
  auto caller = [&] {
    for (int k = 0; k < 2000; ++k) {
      team.run(2, [&](int) {
        if (inside.fetch_add(1) >= 2) overlap.fetch_add(1);  // a third part at once: two jobs
        total.fetch_add(1);
        inside.fetch_sub(1);
      });
    }
  };
  std::thread a(caller), b(caller);
  a.join();
  b.join();
  EXPECT_EQ(total.load(), 2 * 2000 * 2);
  EXPECT_EQ(overlap.load(), 0) << "two jobs ran on the team at once";
}

TEST(ThreadTeam, RunPartsWithoutATeamRunsInOrderOnTheCaller) {
  std::vector<int> order;
  run_parts(nullptr, 4, [&](int t) { order.push_back(t); });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3}));
}

}  // namespace
