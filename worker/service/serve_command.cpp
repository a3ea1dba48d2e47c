// `shearjam-worker --server URL [options]` (or `shearjam-worker serve ...`): work a server's queue
// (docs/service.md "Workers"). Options parsed here; the loop is poll_loop.cpp.
#include <httplib.h>
#include <unistd.h>

#include <cctype>
#include <fstream>
#include <sstream>

#include "common/util/log.hpp"
#include "worker/cli/cli.hpp"
#include "worker/commands.hpp"
#include "worker/runner/provenance.hpp"
#include "worker/service/poll_loop.hpp"
#include "worker/service/thread_count.hpp"

#include <spdlog/spdlog.h>

namespace sj::worker {
namespace {

std::optional<std::string> read_token(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  std::string t = ss.str();
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.erase(0, 1);
  return t;
}

}  // namespace

int cmd_serve(int argc, char** argv) {
  install_stop_signals();
  CLI::App app("Claims jobs from a shearjam-server over HTTP and runs them (docs/service.md).\n"
               "Exit status: 0 done, idle or stopped by SIGTERM/SIGINT; 3 at --time-limit or on "
               "SIGUSR1;\n1 on error; 2 on bad usage. Signals stop the running job at its next "
               "block,\ncheckpoint it and hand it back to the queue.",
               "shearjam-worker");
  cli::configure(app);
  WorkerOptions o;
  std::string token_file;
  // Sentinels for "not given" (given values must pass the ranges below): 0 and -1.
  int threads = 0;
  double time_limit = 0, exit_when_idle = -1, margin = -1;
  app.add_option("--server", o.server_url, "http://HOST:PORT of the shearjam-server")
      ->type_name("URL")
      ->envname("SHEARJAM_SERVER");
  app.add_option("--token-file", token_file, "file holding the server's bearer token")
      ->type_name("FILE")
      ->envname("SHEARJAM_TOKEN_FILE");
  app.add_option("--threads", threads,
                 "engine threads per job (default: SLURM_CPUS_PER_TASK, OMP_NUM_THREADS, the "
                 "cgroup CPU quota, or the CPUs this process may use, first that is set)")
      ->type_name("N")
      ->check(CLI::Range(1, 1024))
      ->envname("SHEARJAM_THREADS");
  app.add_option("--name", o.name, "name shown in the job records (default HOST:PID)")
      ->type_name("NAME")
      ->envname("SHEARJAM_WORKER_NAME");
  app.add_option("--scratch", o.scratch_dir, "folder for temporary HDF5 files (default: TMPDIR)")
      ->type_name("DIR")
      ->envname("SHEARJAM_SCRATCH");
  app.add_flag("--once", o.once, "exit after one job, or at once when the queue is empty");
  app.add_option("--max-jobs", o.max_jobs, "exit 0 after N jobs (0: no limit)")
      ->type_name("N")
      ->check(CLI::Range(int64_t(0), int64_t(1) << 40))
      ->envname("SHEARJAM_MAX_JOBS");
  app.add_option("--exit-when-idle", exit_when_idle,
                 "exit 0 once the server has had no job for this worker for SECONDS")
      ->type_name("SECONDS")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.0, 1e9))
      ->envname("SHEARJAM_EXIT_WHEN_IDLE");
  app.add_option("--time-limit", time_limit,
                 "exit 3 at SECONDS after start; claims only jobs that fit the time left, "
                 "checkpoints and hands back the running one before it")
      ->type_name("SECONDS")
      ->check(cli::finite_number())
      ->check(CLI::Range(1e-3, 1e9))
      ->envname("SHEARJAM_TIME_LIMIT");
  app.add_option("--handback-margin", margin,
                 "seconds before --time-limit at which a running job is handed back "
                 "(default: 10% of the limit, at most 60)")
      ->type_name("SECONDS")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.0, 1e9));
  app.add_option("--assumed-throughput", o.assumed_throughput,
                 "particle-steps per second assumed under --time-limit until this worker has "
                 "measured its own")
      ->type_name("RATE")
      ->check(cli::finite_number())
      ->check(CLI::Range(1.0, 1e15))
      ->capture_default_str();
  app.add_option("--checkpoint-interval", o.checkpoint_interval,
                 "seconds between checkpoint uploads (resume after a lost worker)")
      ->type_name("SECONDS")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.01, 1e7))
      ->capture_default_str();
  app.add_option("--heartbeat", o.heartbeat_max, "longest gap between heartbeats (also 4 per lease)")
      ->type_name("SECONDS")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.05, 1e5))
      ->capture_default_str();
  app.add_option("--idle-poll", o.idle_poll, "seconds between claims while the queue is empty")
      ->type_name("SECONDS")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.01, 1e5))
      ->capture_default_str();
  if (auto code = cli::parse(app, argc, argv)) return *code;
  if (o.server_url.empty())
    return cli::usage_error(app, "--server: is required (http://HOST:PORT, or SHEARJAM_SERVER)");
  bool usable_url = false;
  try {  // cpp-httplib throws on an unsupported scheme and answers is_valid() = false otherwise
    usable_url = httplib::Client(o.server_url).is_valid();
  } catch (const std::exception&) {
  }
  if (!usable_url)
    return cli::usage_error(app, "--server: not a usable URL: " + o.server_url +
                                     " (http://HOST:PORT or https://HOST:PORT)");
  if (!token_file.empty()) {
    auto t = read_token(token_file);
    if (!t || t->empty())
      return cli::usage_error(app, "--token-file: cannot read a token from " + token_file);
    o.token = *t;
  }
  if (time_limit > 0) o.time_limit = time_limit;
  if (exit_when_idle >= 0) o.exit_when_idle = exit_when_idle;
  if (margin >= 0) {
    if (!o.time_limit) return cli::usage_error(app, "--handback-margin: needs --time-limit");
    if (margin >= *o.time_limit)
      return cli::usage_error(app, "--handback-margin: must be less than --time-limit");
    o.handback_margin = margin;
  }
  sj::log::init("shearjam-worker");
  std::string thread_source = "--threads";
  if (threads > 0) {
    o.threads = threads;
  } else {
    const ThreadCount t = default_threads_here();
    o.threads = t.threads;
    thread_source = t.source;
  }
  if (o.name.empty()) o.name = host_name() + ":" + std::to_string(getpid());
  spdlog::info("{} threads (from {})", o.threads, thread_source);
  try {
    return run_worker(o);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitError;
  }
}

}  // namespace sj::worker
