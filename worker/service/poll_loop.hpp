// The queue worker: claim -> (resume from checkpoint) -> run_simulation with a heartbeat thread,
// streamed series and periodic checkpoints -> upload result -> complete (or fail).
#pragma once
#include <string>

namespace sj::worker {

struct WorkerOptions {
  std::string server_url;
  std::string token;
  std::string name;                 // shows in /api/jobs/{id}.worker
  int threads = 1;
  bool once = false;                // exit after one job, or when the queue is empty
  double checkpoint_interval = 300; // seconds between checkpoint uploads
  double heartbeat_max = 2;         // heartbeat at least this often (and 4x per lease)
  double idle_poll = 2;             // wait between claims while the queue is empty
  double backoff_cap = 30;          // longest wait between tries while the server is down
  std::string scratch_dir;          // temporary HDF5 files (default: the system temp dir)
};

// Runs until --once is satisfied (or forever). Returns the process exit status.
int run_worker(const WorkerOptions& options);

}  // namespace sj::worker
