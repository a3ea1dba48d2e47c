// How many threads a worker uses when --threads is not given: the allocation it runs in, not the
// whole machine. Pure (inputs passed in) so the rules are unit-tested; default_threads_here()
// reads the real environment, /sys/fs/cgroup/cpu.max and the CPUs of the affinity mask.
#pragma once
#include <map>
#include <optional>
#include <string>

namespace sj::worker {

struct ThreadCount {
  int threads = 1;
  std::string source;  // "SLURM_CPUS_PER_TASK", "OMP_NUM_THREADS", "cgroup cpu.max", "hardware"
};

// First that holds a usable value: SLURM_CPUS_PER_TASK; OMP_NUM_THREADS (its first entry: "4,2"
// is 4); the cgroup v2 quota in cpu_max ("QUOTA PERIOD" -> ceil(QUOTA / PERIOD); "max ..." is no
// quota); `hardware` (at least 1). Malformed or non-positive values are skipped, never fatal.
ThreadCount default_threads(const std::map<std::string, std::string>& env,
                            const std::optional<std::string>& cpu_max, unsigned hardware);

ThreadCount default_threads_here();

}  // namespace sj::worker
