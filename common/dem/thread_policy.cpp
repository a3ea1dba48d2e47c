// The CPUs a process may use, from its affinity mask (thread_policy.hpp).
#include "common/dem/thread_policy.hpp"

#include <sched.h>

#include <thread>

namespace sj::dem {

int usable_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return int(std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace sj::dem
