// default_threads: Slurm's allocation first, then OMP_NUM_THREADS, then the cgroup v2 quota,
// then the hardware; malformed values fall through to the next source.
#include <gtest/gtest.h>

#include "worker/service/thread_count.hpp"

namespace sj::worker {
namespace {

using Env = std::map<std::string, std::string>;

TEST(ThreadCount, SlurmWinsOverEverything) {
  const ThreadCount t =
      default_threads({{"SLURM_CPUS_PER_TASK", "6"}, {"OMP_NUM_THREADS", "3"}}, "200000 100000", 64);
  EXPECT_EQ(t.threads, 6);
  EXPECT_EQ(t.source, "SLURM_CPUS_PER_TASK");
}

TEST(ThreadCount, OmpNumThreadsNextTakingTheFirstOfANestedList) {
  EXPECT_EQ(default_threads({{"OMP_NUM_THREADS", "3"}}, "200000 100000", 64).threads, 3);
  const ThreadCount t = default_threads({{"OMP_NUM_THREADS", "4,2"}}, std::nullopt, 64);
  EXPECT_EQ(t.threads, 4);
  EXPECT_EQ(t.source, "OMP_NUM_THREADS");
}

TEST(ThreadCount, CgroupQuotaRoundsUpAndMaxMeansNoQuota) {
  EXPECT_EQ(default_threads({}, "200000 100000\n", 64).threads, 2);
  EXPECT_EQ(default_threads({}, "150000 100000", 64).threads, 2);  // 1.5 CPUs
  EXPECT_EQ(default_threads({}, "50000 100000", 64).threads, 1);
  const ThreadCount t = default_threads({}, "400000 100000", 64);
  EXPECT_EQ(t.threads, 4);
  EXPECT_EQ(t.source, "cgroup cpu.max");
  const ThreadCount none = default_threads({}, "max 100000\n", 64);
  EXPECT_EQ(none.threads, 64);
  EXPECT_EQ(none.source, "hardware");
}

TEST(ThreadCount, MalformedValuesFallThrough) {
  const Env bad = {{"SLURM_CPUS_PER_TASK", "two"}, {"OMP_NUM_THREADS", "0"}};
  EXPECT_EQ(default_threads(bad, "200000 100000", 64).threads, 2);
  EXPECT_EQ(default_threads({{"SLURM_CPUS_PER_TASK", ""}}, "garbage", 8).threads, 8);
  EXPECT_EQ(default_threads({{"SLURM_CPUS_PER_TASK", "-3"}}, "0 100000", 8).threads, 8);
  EXPECT_EQ(default_threads({{"OMP_NUM_THREADS", "8x"}}, "100000 0", 5).threads, 5);
  EXPECT_EQ(default_threads({}, std::nullopt, 0).threads, 1);  // hardware unknown
}

}  // namespace
}  // namespace sj::worker
