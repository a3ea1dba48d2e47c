// Real shearjam-worker processes for the fault tests, talking through a PhaseProxy, and the
// accepted completions read off the proxy's records.
#pragma once
#include "tests/faults/fault_harness.hpp"
#include "tests/faults/store_invariants.hpp"

namespace sj::test {

// Short beats and frequent checkpoints, so every phase comes well before a job ends.
inline std::unique_ptr<Process> fault_worker(const std::string& url, const std::string& name,
                                             const std::string& log) {
  return std::make_unique<Process>(
      std::vector<std::string>{bin("worker/shearjam-worker"), "--server", url, "--name", name,
                               "--heartbeat", "0.1", "--idle-poll", "0.1",
                               "--checkpoint-interval", "0.05"},
      log);
}

// An SL job of about half a second of CPU (256 disks): several heartbeats (0.1 s apart) and
// checkpoints come before it ends even on a fast machine, or the phase rules never fire.
inline json phase_job(int64_t seed, double strain_measure = 2.0) {
  return {{"phi", 0.85},         {"gamma_dot", 1e-3},   {"N", 256},
          {"seed", seed},        {"strain_transient", 0.02}, {"strain_measure", strain_measure},
          {"series_blocks", 40}, {"campaign", "faults"}};
}

inline std::vector<AcceptedCompletion> accepted_completions(PhaseProxy& proxy) {
  std::vector<AcceptedCompletion> out;
  for (const auto& r : proxy.records()) {
    const std::string tail = "/complete";
    if (r.status < 200 || r.status >= 300 || r.path.size() < tail.size() ||
        r.path.compare(r.path.size() - tail.size(), tail.size(), tail) != 0)
      continue;
    // /api/worker/jobs/{id}/complete
    const std::string mid = r.path.substr(std::string("/api/worker/jobs/").size());
    out.push_back({std::stoll(mid.substr(0, mid.find('/'))), r.lease});
  }
  return out;
}

inline json job_record(Api& api, int64_t id) { return api.get("/api/jobs/" + std::to_string(id)).j; }

inline bool job_done(Api& api, int64_t id) { return job_record(api, id).value("status", "") == "done"; }

}  // namespace sj::test
