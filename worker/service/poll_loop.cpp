// The worker's main loop: claim with backoff while the server is away, run, repeat, until one of
// the stop conditions of WorkerOptions holds. SIGINT, SIGTERM and SIGUSR1 stop the running job at
// its next block, checkpoint it and hand it back to the queue.
#include "worker/service/poll_loop.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <thread>

#include "common/spec/job_spec.hpp"
#include "worker/service/backoff.hpp"
#include "worker/service/job_session.hpp"
#include "worker/service/server_client.hpp"
#include "worker/service/throughput.hpp"

namespace sj::worker {
namespace {

using Clock = std::chrono::steady_clock;

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

// Sleeps in short slices so a signal ends the wait promptly.
void nap(double seconds) {
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (g_signal == 0 && Clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// SIGUSR1 is the batch system's warning that the allocation ends soon: the same as reaching
// --time-limit. SIGTERM and SIGINT are an ordinary stop.
int exit_status_for_signal(int sig) { return sig == SIGUSR1 ? kExitTimeLimit : kExitOk; }

}  // namespace

void install_stop_signals() {
  // A server that hangs up while a result is being uploaded must give a retry, not kill the worker.
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGUSR1, on_signal);
}

int run_worker(const WorkerOptions& opt) {
  install_stop_signals();
  const auto started = Clock::now();
  std::optional<Clock::time_point> hand_back_at;
  if (opt.time_limit) {
    const double margin = opt.handback_margin.value_or(std::min(60.0, 0.1 * *opt.time_limit));
    hand_back_at = started + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(*opt.time_limit - margin));
  }
  ServerClient client(opt.server_url, opt.token);
  Backoff backoff(0.5, opt.backoff_cap);
  Throughput throughput(opt.assumed_throughput);
  bool reported_down = false;
  int64_t jobs = 0;
  // Since when claims found nothing (a plain time point and flag: GCC 12 misreads an optional one
  // as maybe-uninitialized).
  Clock::time_point idle_since{};
  bool idle = false;
  spdlog::info("{} working for {} with {} threads (engine {})", opt.name, opt.server_url,
               opt.threads, spec::engine_version());
  while (g_signal == 0) {
    if (opt.max_jobs > 0 && jobs >= opt.max_jobs) {
      spdlog::info("{} jobs done (--max-jobs); exiting", jobs);
      return kExitOk;
    }
    ClaimRequest request{opt.name, spec::engine_version(), std::nullopt};
    if (hand_back_at) {
      const double left = seconds_between(Clock::now(), *hand_back_at);
      if (left <= 0) {
        spdlog::info("time limit reached after {} jobs; exiting", jobs);
        return kExitTimeLimit;
      }
      request.max_particle_steps = left * throughput.rate() * opt.claim_safety;
    }
    std::optional<ClaimedJob> job;
    try {
      job = client.claim(request);
      if (reported_down) spdlog::info("server is back");
      reported_down = false;
      backoff.reset();
    } catch (const ServerUnreachable& e) {
      if (!reported_down) spdlog::warn("{}; retrying with backoff", e.what());
      reported_down = true;
      idle = false;  // an unreachable server is not an empty queue
      nap(backoff.next());
      continue;
    } catch (const ServerRejected& e) {
      spdlog::error("{}", e.what());
      if (e.status == 401 || e.status == 403) return kExitError;  // a wrong token stays wrong
      nap(backoff.next());
      continue;
    }
    if (!job) {
      if (opt.once) return kExitOk;
      if (opt.exit_when_idle) {
        if (!idle) idle_since = Clock::now();
        idle = true;
        if (seconds_between(idle_since, Clock::now()) >= *opt.exit_when_idle) {
          spdlog::info("no job for {} s (--exit-when-idle) after {} jobs; exiting",
                       *opt.exit_when_idle, jobs);
          return kExitOk;
        }
      }
      // Not past the hand-back time: an idle worker at its limit exits on time.
      nap(hand_back_at ? std::clamp(seconds_between(Clock::now(), *hand_back_at), 0.0, opt.idle_poll)
                       : opt.idle_poll);
      continue;
    }
    idle = false;
    spdlog::info("job {} claimed (attempt {}{})", job->id, job->attempt,
                 job->estimated_particle_steps
                     ? ", estimated " + std::to_string(*job->estimated_particle_steps) +
                           " particle-steps"
                     : std::string());
    SessionReport report;
    try {
      report = run_claimed_job(client, *job, opt, StopControl{g_signal, hand_back_at});
    } catch (const std::exception& e) {
      spdlog::error("job {}: {}", job->id, e.what());
    }
    ++jobs;
    throughput.add(report.particle_steps, report.seconds);
    spdlog::info("job {} {} in {:.3f} s ({:.3g} particle-steps/s; this worker {:.3g})", job->id,
                 to_string(report.end), report.seconds,
                 report.seconds > 0 ? report.particle_steps / report.seconds : 0.0,
                 throughput.rate());
    if (report.end == SessionEnd::kTimeLimit) return kExitTimeLimit;
    if (g_signal != 0) break;
    if (opt.once) return report.end == SessionEnd::kDone ? kExitOk : kExitError;
  }
  spdlog::info("stopped by signal {} after {} jobs", int(g_signal), jobs);
  return exit_status_for_signal(g_signal);
}

}  // namespace sj::worker
