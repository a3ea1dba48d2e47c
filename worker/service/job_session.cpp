// A claimed job: the engine runs on this thread; a heartbeat thread reports progress and the
// streamed series rows and turns a "cancelled"/"lost" answer into should_stop() = true.
#include "worker/service/job_session.hpp"


#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <spdlog/spdlog.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/dem/run.hpp"
#include "common/dem/thread_policy.hpp"
#include "common/h5/h5_layout.hpp"
#include "common/h5/isolated_read.hpp"
#include "common/spec/job_spec.hpp"
#include "common/spec/run_summary_json.hpp"
#include "common/util/memory_policy.hpp"
#include "worker/runner/provenance.hpp"
#include "worker/service/backoff.hpp"

namespace sj::worker {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;


json row_json(const dem::SeriesRow& r) {
  return {{"strain", r.strain}, {"time", r.time},   {"S", r.S},
          {"P", r.P},           {"S_kin", r.S_kin}, {"P_kin", r.P_kin},
          {"kinetic_energy", r.kinetic_energy},     {"z", r.z}, {"S_end", r.S_end}};
}

// The result summary the server aggregates without reading HDF5 (docs/service.md "Points").
json summary_json(const dem::RunSummary& s, int64_t attempt) {
  json j = spec::run_summary_json(s);
  j["attempt"] = attempt;
  return j;
}

std::string scratch_file(const WorkerOptions& opt, int64_t id, const char* what) {
  std::string dir = opt.scratch_dir.empty() ? std::filesystem::temp_directory_path().string()
                                            : opt.scratch_dir;
  return dir + "/sj-worker-" + std::to_string(getpid()) + "-job" + std::to_string(id) + "-" +
         what + ".h5";
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Retries a call while the server is unreachable (it may be restarting), and a few times on a 5xx
// answer (SQLITE_BUSY past the busy timeout, a full disk that is being cleared): result upload and
// complete are idempotent under one lease (docs/service.md "Complete"), so a retry can only finish
// the job, and giving up would leave a computed result to be run again. Other errors go up.
template <typename F>
void until_reached(F&& f, const WorkerOptions& opt, const std::atomic<int>& interrupt) {
  constexpr int kServerErrorRetries = 8;
  Backoff backoff(0.5, opt.backoff_cap);
  int server_errors = 0;
  for (;;) {
    try {
      f();
      return;
    } catch (const ServerUnreachable& e) {
      if (interrupt) throw;
      spdlog::warn("{}; retrying", e.what());
    } catch (const ServerRejected& e) {
      if (interrupt || e.status < 500 || ++server_errors > kServerErrorRetries) throw;
      spdlog::warn("{} (server error {} of {}); retrying", e.what(), server_errors,
                   kServerErrorRetries);
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(backoff.next()));
  }
}

// Progress and rows waiting for the next heartbeat, shared with the heartbeat thread.
struct Shared {
  std::mutex mu;
  std::condition_variable cv;
  std::vector<json> pending;  // {"index", "row"}
  json running;
  double progress = 0;
  bool finished = false;
  std::atomic<bool> stop{false};
  std::atomic<bool> cancelled{false}, lost{false};
};

void heartbeat_loop(ServerClient& client, const ClaimedJob& job, double interval, Shared& sh) {
  std::unique_lock lock(sh.mu);
  while (!sh.finished) {
    sh.cv.wait_for(lock, std::chrono::duration<double>(interval), [&] { return sh.finished; });
    if (sh.finished) break;
    std::vector<json> rows;
    rows.swap(sh.pending);
    json body = {{"progress", sh.progress}, {"running", sh.running}, {"series", rows}};
    lock.unlock();
    bool sent = false;
    try {
      if (!client.heartbeat(job, body)) sh.cancelled = true;
      sent = true;
    } catch (const LeaseGone& e) {
      sh.lost = true;
      sent = true;
    } catch (const std::exception& e) {
      // The job goes on: the rows are sent with the next beat that gets through.
      spdlog::warn("job {}: heartbeat: {}", job.id, e.what());
    }
    lock.lock();
    if (!sent) sh.pending.insert(sh.pending.begin(), rows.begin(), rows.end());
    if (sh.cancelled || sh.lost) sh.stop = true;
  }
}

}  // namespace

const char* to_string(SessionEnd e) {
  switch (e) {
    case SessionEnd::kDone: return "done";
    case SessionEnd::kFailed: return "failed";
    case SessionEnd::kCancelled: return "cancelled";
    case SessionEnd::kLost: return "lost its lease";
    case SessionEnd::kInterrupted: return "handed back (signal)";
    case SessionEnd::kTimeLimit: return "handed back (time limit)";
  }
  return "failed";
}

SessionReport run_claimed_job(ServerClient& client, const ClaimedJob& job,
                              const WorkerOptions& opt, const StopControl& stop) {
  SessionReport report;
  auto parsed = spec::parse_job_spec(job.spec);
  if (!parsed) {
    client.fail(job, "stored spec rejected by this worker: " + parsed.error().to_string(), false);
    return report;
  }
  const spec::JobSpec& spec = parsed.value();
  const std::string spec_text = spec::to_json(spec).dump();
  dem::RunConfig config = spec::to_run_config(spec);
  config.threads = opt.threads;

  h5::Provenance prov = build_provenance();
  prov.worker = opt.name;
  // What will run (checkpoints carry it); the result takes the engine's own count below.
  prov.threads = dem::engine_threads(config.N, opt.threads);
  h5::CheckpointHistory history;  // carried into this session's checkpoints
  history.started = iso_utc_now();
  prov.started = history.started;

  double resumed_from = -1;
  int64_t resumed_steps = 0;
  const std::string ckpt_in = scratch_file(opt, job.id, "resume");
  if (job.has_checkpoint) {
    try {
      if (auto bytes = client.get_checkpoint(job)) {
        std::ofstream(ckpt_in, std::ios::binary) << *bytes;
        h5::Checkpoint c = h5::read_checkpoint_isolated(ckpt_in);
        auto cspec = spec::parse_job_spec(json::parse(c.job_spec_json, nullptr, false));
        if (cspec && spec::canonical_key(cspec.value()) == spec::canonical_key(spec)) {
          resumed_from = c.state.strain - c.resume.strain_origin;
          resumed_steps = c.resume.steps;
          history.resumes = c.history.resumes + 1;
          if (!c.history.started.empty()) history.started = c.history.started;
          config.init = std::move(c.state);
          config.resume = std::move(c.resume);
          spdlog::info("job {}: resuming from its checkpoint at strain {} (resume {})", job.id,
                       resumed_from, history.resumes);
        } else {
          spdlog::warn("job {}: checkpoint belongs to another spec; starting from zero", job.id);
        }
      }
    } catch (const std::exception& e) {
      spdlog::warn("job {}: unusable checkpoint ({}); starting from zero", job.id, e.what());
    }
    std::filesystem::remove(ckpt_in);
  }
  prov.resumes = history.resumes;
  prov.started = history.started;

  // First touches in huge pages; before the heartbeat thread starts, so that no other allocation
  // lands in the room while it is made.
  util::reserve_heap(dem::run_heap_bytes(config.N));
  Shared sh;
  const double interval = std::max(0.05, std::min(opt.heartbeat_max, job.heartbeat_seconds));
  std::thread beat([&] { heartbeat_loop(client, job, interval, sh); });
  auto last_ckpt = Clock::now();
  const std::string ckpt_out = scratch_file(opt, job.id, "checkpoint");
  // Set once, at the first block after a stop request: the block's state is then checkpointed
  // and the run ends at the should_stop that follows.
  std::optional<ReleaseReason> stopping;
  bool server_has_checkpoint = job.has_checkpoint;
  int64_t last_steps = resumed_steps;

  dem::RunHooks hooks;
  hooks.should_stop = [&] { return sh.stop.load() || stopping.has_value(); };
  hooks.on_block = [&](const dem::BlockReport& b) {
    last_steps = b.steps;
    {
      std::lock_guard lock(sh.mu);
      const bool row_in_series = !b.series.empty() && &b.series.back() == &b.row;
      const int64_t index = int64_t(b.series.size()) - (row_in_series ? 1 : 0);
      sh.pending.push_back({{"index", index}, {"row", row_json(b.row)}});
      sh.progress = std::clamp(b.progress.fraction, 0.0, 1.0);
      sh.running = {{"strain_done", b.progress.strain_done},
                    {"fraction", b.progress.fraction},
                    {"steps_per_second", b.progress.steps_per_second},
                    {"measuring", b.progress.measuring},
                    {"S", b.progress.S.mean}, {"S_err", b.progress.S.err},
                    {"P", b.progress.P.mean}, {"P_err", b.progress.P.err},
                    {"attempt", job.attempt}};
      if (resumed_from >= 0) sh.running["resumed_from_strain"] = resumed_from;
    }
    if (!stopping) {
      if (stop.signal.load() != 0) {
        stopping = ReleaseReason::kSignal;
      } else if (stop.hand_back_at && Clock::now() >= *stop.hand_back_at) {
        stopping = ReleaseReason::kTimeLimit;
      }
    }
    if (!stopping &&
        std::chrono::duration<double>(Clock::now() - last_ckpt).count() < opt.checkpoint_interval)
      return;
    last_ckpt = Clock::now();
    try {
      h5::write_checkpoint(ckpt_out, b.state, b.series, b.steps, b.strain_origin, b.preparation,
                           spec_text, history);
      client.put_checkpoint(job, slurp(ckpt_out));
      server_has_checkpoint = true;
    } catch (const std::exception& e) {
      // A missed checkpoint only costs recomputation after a crash; the job goes on.
      spdlog::warn("job {}: checkpoint not saved: {}", job.id, e.what());
    }
  };

  const auto run_start = Clock::now();
  dem::RunOutcome out = dem::run_simulation(config, hooks);
  report.seconds = std::chrono::duration<double>(Clock::now() - run_start).count();
  prov.finished = iso_utc_now();
  if (out.status == dem::RunOutcome::Status::kDone) prov.threads = out.summary.threads;
  {
    std::lock_guard lock(sh.mu);
    sh.finished = true;
  }
  sh.cv.notify_all();
  beat.join();
  std::filesystem::remove(ckpt_out);
  const int64_t steps_now = out.status == dem::RunOutcome::Status::kDone ? out.summary.steps : last_steps;
  report.particle_steps = double(spec.N) * double(std::max<int64_t>(0, steps_now - resumed_steps));

  if (sh.lost) {
    spdlog::warn("job {}: lease lost (expired and handed on); dropping the job", job.id);
    report.end = SessionEnd::kLost;
    return report;
  }
  if (sh.cancelled) {
    spdlog::info("job {}: cancelled on the server; stopped", job.id);
    report.end = SessionEnd::kCancelled;
    return report;
  }
  try {
    if (out.status == dem::RunOutcome::Status::kCancelled) {
      const ReleaseReason reason = stopping.value_or(ReleaseReason::kSignal);
      report.end = reason == ReleaseReason::kTimeLimit ? SessionEnd::kTimeLimit
                                                       : SessionEnd::kInterrupted;
      if (!client.release(job, reason, server_has_checkpoint)) {
        // A server from before the release endpoint: the old hand-back, which spends an attempt.
        client.fail(job, "worker " + opt.name + " was stopped (" + to_string(reason) +
                             "); job handed back", true);
      }
      spdlog::info("job {}: checkpointed and released ({})", job.id, to_string(reason));
      return report;
    }
    if (out.status == dem::RunOutcome::Status::kFailed) {
      client.fail(job, out.error.empty() ? "engine failed without a message" : out.error, false);
      return report;
    }
    const std::string result = scratch_file(opt, job.id, "result");
    h5::write_result(result, out.final_state, out.series, out.summary, spec_text,
                     spec.strain_transient, prov);
    const std::string bytes = slurp(result);
    std::filesystem::remove(result);
    json rows = json::array();
    for (const auto& r : out.series) rows.push_back(row_json(r));
    json summary = summary_json(out.summary, job.attempt);
    summary["provenance"] = provenance_json(prov);
    json body = {{"summary", summary}, {"series", rows}};
    until_reached([&] { client.put_result(job, bytes); }, opt, stop.signal);
    until_reached([&] { client.complete(job, body); }, opt, stop.signal);
    report.end = SessionEnd::kDone;
    return report;
  } catch (const LeaseGone& e) {
    spdlog::warn("job {}: lease gone before the server accepted it: {}", job.id, e.what());
    report.end = e.cancelled ? SessionEnd::kCancelled : SessionEnd::kLost;
    return report;
  } catch (const ServerRejected& e) {
    spdlog::error("job {}: server rejected the result: {}", job.id, e.what());
    report.end = SessionEnd::kFailed;
    return report;
  } catch (const ServerUnreachable& e) {
    spdlog::error("job {}: {}", job.id, e.what());
    report.end = SessionEnd::kInterrupted;
    return report;
  } catch (const std::exception& e) {
    // Local trouble (disk full, HDF5 error): another worker may do better, so retry.
    try {
      client.fail(job, std::string("worker ") + opt.name + ": " + e.what(), true);
    } catch (const std::exception& e2) {
      spdlog::error("job {}: could not report failure: {}", job.id, e2.what());
    }
    report.end = SessionEnd::kFailed;
    return report;
  }
}

}  // namespace sj::worker
