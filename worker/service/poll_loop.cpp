// The worker's main loop: claim with backoff while the server is away, run, repeat. SIGINT and
// SIGTERM hand the running job back to the queue (its checkpoint kept) and end the loop.
#include "worker/service/poll_loop.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <thread>

#include "worker/service/backoff.hpp"
#include "worker/service/job_session.hpp"
#include "worker/service/server_client.hpp"

namespace sj::worker {
namespace {

std::atomic<bool> g_interrupt{false};
void on_signal(int) { g_interrupt = true; }

// Sleeps in short slices so a signal ends the wait promptly.
void nap(double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!g_interrupt && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

}  // namespace

int run_worker(const WorkerOptions& opt) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  ServerClient client(opt.server_url, opt.token);
  Backoff backoff(0.5, opt.backoff_cap);
  bool reported_down = false;
  std::fprintf(stderr, "shearjam-worker: %s working for %s\n", opt.name.c_str(),
               opt.server_url.c_str());
  while (!g_interrupt) {
    std::optional<ClaimedJob> job;
    try {
      job = client.claim(opt.name);
      if (reported_down) std::fprintf(stderr, "shearjam-worker: server is back\n");
      reported_down = false;
      backoff.reset();
    } catch (const ServerUnreachable& e) {
      if (!reported_down) std::fprintf(stderr, "shearjam-worker: %s; retrying with backoff\n", e.what());
      reported_down = true;
      nap(backoff.next());
      continue;
    } catch (const ServerRejected& e) {
      std::fprintf(stderr, "shearjam-worker: %s\n", e.what());
      if (e.status == 401 || e.status == 403) return 1;  // waiting will not fix a wrong token
      nap(backoff.next());
      continue;
    }
    if (!job) {
      if (opt.once) return 0;
      nap(opt.idle_poll);
      continue;
    }
    std::fprintf(stderr, "shearjam-worker: job %lld claimed (attempt %lld)\n", (long long)job->id,
                 (long long)job->attempt);
    SessionEnd end = SessionEnd::kFailed;
    try {
      end = run_claimed_job(client, *job, opt, g_interrupt);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "shearjam-worker: job %lld: %s\n", (long long)job->id, e.what());
    }
    std::fprintf(stderr, "shearjam-worker: job %lld %s\n", (long long)job->id,
                 end == SessionEnd::kDone        ? "done"
                 : end == SessionEnd::kCancelled ? "cancelled"
                 : end == SessionEnd::kLost      ? "lost its lease"
                 : end == SessionEnd::kInterrupted ? "handed back"
                                                   : "failed");
    if (opt.once) return end == SessionEnd::kDone ? 0 : 1;
  }
  return 0;
}

}  // namespace sj::worker
