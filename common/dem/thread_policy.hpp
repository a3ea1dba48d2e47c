// How many threads pay for a system of n disks. Below a few thousand disks the hand-offs
// between the threads (thread_team.hpp) and the cross pairs each range re-evaluates cost more than
// a second core saves (docs/performance.md, "Threads"), so the engine uses min(requested, threads
// that pay). Results do not depend on the thread count, so this changes speed only.
#pragma once
#include <algorithm>
#include <cstdint>

namespace sj::dem {

// Disks per thread below which an extra thread does not pay (measured with
// bench/engine_throughput/run.py: 2 threads gain at N = 4000, lose at N = 1000).
inline constexpr int64_t kMinDisksPerThread = 2000;

inline int threads_that_pay(int64_t n, int requested) {
  const int64_t useful = std::max<int64_t>(1, n / kMinDisksPerThread);
  return int(std::max<int64_t>(1, std::min<int64_t>(requested, useful)));
}

// CPUs the calling thread may run on: its affinity mask (taskset, a cgroup cpuset, a batch
// system's binding), at least 1.
int usable_cpus();

// The threads the engine runs: those that pay, and no more than the CPUs it may use. A team
// larger than its CPUs waits on a descheduled thread at every hand-off: N = 4000 on 2 threads
// pinned to one CPU ran 60x slower than on one thread (docs/performance.md "Threads").
inline int engine_threads(int64_t n, int requested) {
  return std::min(threads_that_pay(n, requested), usable_cpus());
}

}  // namespace sj::dem
