// The engine's thread choice: never more than asked or than the CPUs it may use, one thread for
// small systems.
#include "common/dem/thread_policy.hpp"

#include <gtest/gtest.h>
#include <sched.h>

#include <algorithm>

using namespace sj::dem;

TEST(ThreadPolicy, SmallSystemsRunOnOneThread) {
  EXPECT_EQ(threads_that_pay(1000, 2), 1);
  EXPECT_EQ(threads_that_pay(kMinDisksPerThread * 2 - 1, 2), 1);
  EXPECT_EQ(threads_that_pay(2, 16), 1);
}

TEST(ThreadPolicy, LargeSystemsGetWhatTheyAskForAndNoMore) {
  EXPECT_EQ(threads_that_pay(kMinDisksPerThread * 2, 2), 2);
  EXPECT_EQ(threads_that_pay(1000000, 2), 2);
  EXPECT_EQ(threads_that_pay(1000000, 1), 1);
  EXPECT_EQ(threads_that_pay(16000, 64), 8);
  EXPECT_EQ(threads_that_pay(16000, 0), 1);
}

// Under an affinity mask of one CPU (taskset, a cpuset) a team of two waits on a descheduled
// thread at every hand-off: the engine runs one thread there, whatever was asked.
TEST(ThreadPolicy, NeverMoreThreadsThanTheCpusTheThreadMayUse) {
  cpu_set_t all;
  ASSERT_EQ(sched_getaffinity(0, sizeof(all), &all), 0);
  const int count = CPU_COUNT(&all);
  EXPECT_EQ(usable_cpus(), count);
  EXPECT_EQ(engine_threads(1000000, 64), std::min(64, count));
  int first = 0;
  while (!CPU_ISSET(first, &all)) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof(one), &one), 0);
  const int usable_one = usable_cpus(), threads_one = engine_threads(1000000, 2);
  ASSERT_EQ(sched_setaffinity(0, sizeof(all), &all), 0);  // restored before any assertion fails
  EXPECT_EQ(usable_one, 1);
  EXPECT_EQ(threads_one, 1);
  EXPECT_EQ(usable_cpus(), count);
}
