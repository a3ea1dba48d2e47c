// The worker's default thread count (thread_count.hpp).
#include "worker/service/thread_count.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/dem/thread_policy.hpp"

namespace sj::worker {
namespace {

// Whole-string positive integer up to 4096 (more threads than that is a typo, not a machine).
std::optional<int> positive_int(const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || v < 1 || v > 4096) return std::nullopt;
  return int(v);
}

std::optional<int> from_cpu_max(const std::string& text) {
  std::istringstream in(text);
  std::string quota, period;
  if (!(in >> quota >> period) || quota == "max") return std::nullopt;
  char* end = nullptr;
  const double q = std::strtod(quota.c_str(), &end);
  if (*end != '\0' || !(q > 0)) return std::nullopt;
  const double p = std::strtod(period.c_str(), &end);
  if (*end != '\0' || !(p > 0)) return std::nullopt;
  // A fractional quota (1.5 CPUs) still gets a thread for its fraction.
  return int(std::min(4096.0, std::ceil(q / p - 1e-9)));
}

}  // namespace

ThreadCount default_threads(const std::map<std::string, std::string>& env,
                            const std::optional<std::string>& cpu_max, unsigned hardware) {
  if (auto it = env.find("SLURM_CPUS_PER_TASK"); it != env.end())
    if (auto n = positive_int(it->second)) return {*n, "SLURM_CPUS_PER_TASK"};
  if (auto it = env.find("OMP_NUM_THREADS"); it != env.end())
    if (auto n = positive_int(it->second.substr(0, it->second.find(','))))
      return {*n, "OMP_NUM_THREADS"};
  if (cpu_max)
    if (auto n = from_cpu_max(*cpu_max)) return {*n, "cgroup cpu.max"};
  return {int(std::max(1u, hardware)), "hardware"};
}

ThreadCount default_threads_here() {
  std::map<std::string, std::string> env;
  for (const char* name : {"SLURM_CPUS_PER_TASK", "OMP_NUM_THREADS"})
    if (const char* v = std::getenv(name)) env[name] = v;
  std::optional<std::string> cpu_max;
  if (std::ifstream in("/sys/fs/cgroup/cpu.max"); in) {
    std::stringstream ss;
    ss << in.rdbuf();
    cpu_max = ss.str();
  }
  // The affinity mask, not the machine's CPU count: under taskset or a cpuset a team sized to the
  // machine waits on descheduled threads (thread_policy.hpp).
  return default_threads(env, cpu_max, unsigned(dem::usable_cpus()));
}

}  // namespace sj::worker
