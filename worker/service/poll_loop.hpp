// The queue worker: claim -> (resume from checkpoint) -> run_simulation with a heartbeat thread,
// streamed series and periodic checkpoints -> upload result -> complete (or fail).
#pragma once
#include <cstdint>
#include <optional>
#include <string>

namespace sj::worker {

struct WorkerOptions {
  std::string server_url;
  std::string token;
  std::string name;                 // shows in /api/jobs/{id}.worker
  int threads = 1;
  bool once = false;                // exit after one job, or when the queue is empty
  int64_t max_jobs = 0;             // > 0: exit 0 after this many jobs ended (any way)
  std::optional<double> exit_when_idle;  // exit 0 once no job was handed out for this long
  // Exit 3 at this many seconds after start; jobs are stopped, checkpointed and handed back
  // handback_margin before it, and claims ask only for jobs that fit the time left.
  std::optional<double> time_limit;
  std::optional<double> handback_margin;  // default min(60 s, 10% of the limit)
  double assumed_throughput = 2e6;  // particle-steps/s before this worker measured its own
  double claim_safety = 0.5;        // claim only jobs estimated to take <= this x time left
  double checkpoint_interval = 300; // seconds between checkpoint uploads
  double heartbeat_max = 2;         // heartbeat at least this often (and 4x per lease)
  double idle_poll = 2;             // wait between claims while the queue is empty
  double backoff_cap = 30;          // longest wait between tries while the server is down
  std::string scratch_dir;          // temporary HDF5 files (default: the system temp dir)
};

// Process exit statuses of the queue worker.
inline constexpr int kExitOk = 0, kExitError = 1, kExitTimeLimit = 3;

// Routes SIGINT, SIGTERM and SIGUSR1 to the worker's stop flag. Called first thing by the serve
// command (a signal while it starts up then ends it cleanly instead of killing it) and again by
// run_worker; idempotent.
void install_stop_signals();

// Runs until a stop condition (--once, --max-jobs, --exit-when-idle, --time-limit, a signal).
// Returns the process exit status: 0 done/idle/SIGTERM, 3 time limit (or SIGUSR1), 1 error.
int run_worker(const WorkerOptions& options);

}  // namespace sj::worker
