// One claimed job from start to finish on this worker: resume, run with heartbeats, checkpoint,
// upload, complete. Which end it came to tells the poll loop what to do next.
#pragma once
#include <atomic>

#include "worker/service/poll_loop.hpp"
#include "worker/service/server_client.hpp"

namespace sj::worker {

enum class SessionEnd { kDone, kFailed, kCancelled, kLost, kInterrupted };

// `interrupt` (set by a signal) stops the job at the next block and hands it back to the queue.
SessionEnd run_claimed_job(ServerClient& client, const ClaimedJob& job, const WorkerOptions& opt,
                           const std::atomic<bool>& interrupt);

}  // namespace sj::worker
