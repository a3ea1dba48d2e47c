// One claimed job from start to finish on this worker: resume, run with heartbeats, checkpoint,
// upload, complete, or checkpoint and hand back. Which end it came to tells the poll loop what
// to do next.
#pragma once
#include <atomic>
#include <chrono>
#include <optional>

#include "worker/service/poll_loop.hpp"
#include "worker/service/server_client.hpp"

namespace sj::worker {

enum class SessionEnd { kDone, kFailed, kCancelled, kLost, kInterrupted, kTimeLimit };
const char* to_string(SessionEnd e);

// When to stop a running job early: `signal` (the number of a received SIGTERM/SIGINT/SIGUSR1,
// 0 for none) or the clock passing `hand_back_at`. Either way the job stops at its next block,
// uploads a checkpoint and is released back to the queue without spending an attempt.
struct StopControl {
  const std::atomic<int>& signal;
  std::optional<std::chrono::steady_clock::time_point> hand_back_at;
};

struct SessionReport {
  SessionEnd end = SessionEnd::kFailed;
  double particle_steps = 0;  // disks x MD steps computed in this session (not before a resume)
  double seconds = 0;         // wall time of the engine run
};

SessionReport run_claimed_job(ServerClient& client, const ClaimedJob& job,
                              const WorkerOptions& opt, const StopControl& stop);

}  // namespace sj::worker
