// A claimed job: the engine runs on this thread; a heartbeat thread reports progress and the
// streamed series rows and turns a "cancelled"/"lost" answer into should_stop() = true.
#include "worker/service/job_session.hpp"


#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/dem/run.hpp"
#include "common/h5/h5_layout.hpp"
#include "common/spec/job_spec.hpp"
#include "common/spec/run_summary_json.hpp"
#include "worker/service/backoff.hpp"

namespace sj::worker {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

void log(const char* fmt, const std::string& a, int64_t id) {
  std::fprintf(stderr, "shearjam-worker: job %lld: ", (long long)id);
  std::fprintf(stderr, fmt, a.c_str());
  std::fputc('\n', stderr);
}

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

// Retries a call while the server is unreachable (it may be restarting); other errors go up.
template <typename F>
void until_reached(F&& f, const WorkerOptions& opt, const std::atomic<bool>& interrupt) {
  Backoff backoff(0.5, opt.backoff_cap);
  for (;;) {
    try {
      f();
      return;
    } catch (const ServerUnreachable& e) {
      if (interrupt) throw;
      std::fprintf(stderr, "shearjam-worker: %s; retrying\n", e.what());
      std::this_thread::sleep_for(std::chrono::duration<double>(backoff.next()));
    }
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
      std::fprintf(stderr, "shearjam-worker: job %lld: heartbeat: %s\n", (long long)job.id, e.what());
    }
    lock.lock();
    if (!sent) sh.pending.insert(sh.pending.begin(), rows.begin(), rows.end());
    if (sh.cancelled || sh.lost) sh.stop = true;
  }
}

}  // namespace

SessionEnd run_claimed_job(ServerClient& client, const ClaimedJob& job, const WorkerOptions& opt,
                           const std::atomic<bool>& interrupt) {
  auto parsed = spec::parse_job_spec(job.spec);
  if (!parsed) {
    client.fail(job, "stored spec rejected by this worker: " + parsed.error().to_string(), false);
    return SessionEnd::kFailed;
  }
  const spec::JobSpec& spec = parsed.value();
  const std::string spec_text = spec::to_json(spec).dump();
  dem::RunConfig config = spec::to_run_config(spec);
  config.threads = opt.threads;

  double resumed_from = -1;
  const std::string ckpt_in = scratch_file(opt, job.id, "resume");
  if (job.has_checkpoint) {
    try {
      if (auto bytes = client.get_checkpoint(job)) {
        std::ofstream(ckpt_in, std::ios::binary) << *bytes;
        h5::Checkpoint c = h5::read_checkpoint(ckpt_in);
        auto cspec = spec::parse_job_spec(json::parse(c.job_spec_json, nullptr, false));
        if (cspec && spec::canonical_key(cspec.value()) == spec::canonical_key(spec)) {
          resumed_from = c.state.strain - c.resume.strain_origin;
          config.init = std::move(c.state);
          config.resume = std::move(c.resume);
          log("resuming from its checkpoint at strain %s", std::to_string(resumed_from), job.id);
        } else {
          log("%s", "checkpoint belongs to another spec; starting from zero", job.id);
        }
      }
    } catch (const std::exception& e) {
      log("unusable checkpoint (%s); starting from zero", e.what(), job.id);
    }
    std::filesystem::remove(ckpt_in);
  }

  Shared sh;
  const double interval = std::max(0.05, std::min(opt.heartbeat_max, job.heartbeat_seconds));
  std::thread beat([&] { heartbeat_loop(client, job, interval, sh); });
  auto last_ckpt = Clock::now();
  const std::string ckpt_out = scratch_file(opt, job.id, "checkpoint");

  dem::RunHooks hooks;
  hooks.should_stop = [&] { return sh.stop.load() || interrupt.load(); };
  hooks.on_block = [&](const dem::BlockReport& b) {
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
    if (std::chrono::duration<double>(Clock::now() - last_ckpt).count() < opt.checkpoint_interval)
      return;
    last_ckpt = Clock::now();
    try {
      h5::write_checkpoint(ckpt_out, b.state, b.series, b.steps, b.strain_origin, b.preparation,
                           spec_text);
      client.put_checkpoint(job, slurp(ckpt_out));
    } catch (const std::exception& e) {
      // A missed checkpoint only costs recomputation after a crash; the job goes on.
      log("checkpoint not saved: %s", e.what(), job.id);
    }
  };

  dem::RunOutcome out = dem::run_simulation(config, hooks);
  {
    std::lock_guard lock(sh.mu);
    sh.finished = true;
  }
  sh.cv.notify_all();
  beat.join();
  std::filesystem::remove(ckpt_out);

  if (sh.lost) {
    log("%s", "lease lost (expired and handed on); dropping the job", job.id);
    return SessionEnd::kLost;
  }
  if (sh.cancelled) {
    log("%s", "cancelled on the server; stopped", job.id);
    return SessionEnd::kCancelled;
  }
  try {
    if (out.status == dem::RunOutcome::Status::kCancelled) {
      client.fail(job, "worker " + opt.name + " was stopped (signal); job handed back", true);
      return SessionEnd::kInterrupted;
    }
    if (out.status == dem::RunOutcome::Status::kFailed) {
      client.fail(job, out.error.empty() ? "engine failed without a message" : out.error, false);
      return SessionEnd::kFailed;
    }
    const std::string result = scratch_file(opt, job.id, "result");
    h5::write_result(result, out.final_state, out.series, out.summary, spec_text,
                     spec.strain_transient);
    const std::string bytes = slurp(result);
    std::filesystem::remove(result);
    json rows = json::array();
    for (const auto& r : out.series) rows.push_back(row_json(r));
    json body = {{"summary", summary_json(out.summary, job.attempt)}, {"series", rows}};
    until_reached([&] { client.put_result(job, bytes); }, opt, interrupt);
    until_reached([&] { client.complete(job, body); }, opt, interrupt);
    return SessionEnd::kDone;
  } catch (const LeaseGone& e) {
    log("lease gone before the result was accepted: %s", e.what(), job.id);
    return e.cancelled ? SessionEnd::kCancelled : SessionEnd::kLost;
  } catch (const ServerRejected& e) {
    log("server rejected the result: %s", e.what(), job.id);
    return SessionEnd::kFailed;
  } catch (const ServerUnreachable& e) {
    log("%s", e.what(), job.id);
    return SessionEnd::kInterrupted;
  } catch (const std::exception& e) {
    // Local trouble (disk full, HDF5 error): another worker may do better, so retry.
    try {
      client.fail(job, std::string("worker ") + opt.name + ": " + e.what(), true);
    } catch (const std::exception& e2) {
      log("could not report failure: %s", e2.what(), job.id);
    }
    return SessionEnd::kFailed;
  }
}

}  // namespace sj::worker
