// `shearjam-worker run JOB.json --out RESULT.h5 [--threads T] [--init CONFIG.h5]`: one job in this
// process, result written as docs/hdf5.md's layout, one-line JSON summary on stdout.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/dem/run.hpp"
#include "common/dem/thread_policy.hpp"
#include "common/h5/h5_layout.hpp"
#include "common/spec/job_spec.hpp"
#include "common/spec/run_summary_json.hpp"
#include "common/util/log.hpp"
#include "common/util/memory_policy.hpp"
#include "worker/cli/cli.hpp"
#include "worker/commands.hpp"
#include "worker/runner/init_config.hpp"
#include "worker/runner/job_file.hpp"
#include "worker/runner/provenance.hpp"

namespace sj::worker {
namespace {

int failure(const std::string& msg) {
  spdlog::error("{}", msg);
  return 1;
}

}  // namespace

int cmd_run(int argc, char** argv) {
  CLI::App app("Runs one job (docs/interfaces.md \"Job specification\") and writes RESULT.h5 "
               "(docs/hdf5.md).\nPrints {\"S\":..,\"S_err\":..,\"P\":..,...,\"provenance\":{..},"
               "\"out\":\"RESULT.h5\"} on stdout.\nExit 0 ok, 1 failure, 2 bad usage.",
               "shearjam-worker run");
  cli::configure(app);
  std::vector<std::string> jobs;
  std::string out, init_path;
  int threads = 1;
  app.add_option("JOB.json", jobs, "the job specification");
  app.add_option("--out", out, "result file (written atomically; nothing on failure)")
      ->type_name("FILE");
  app.add_option("--threads", threads, "engine threads (results do not depend on it)")
      ->type_name("N")
      ->check(CLI::Range(1, 1024))
      ->envname("SHEARJAM_THREADS")
      ->capture_default_str();
  app.add_option("--init", init_path,
                 "start from CONFIG.h5's /config (any N >= 2 and diameters; the job's N and phi "
                 "must match the file); a result file continues that run")
      ->type_name("CONFIG.h5");
  if (auto code = cli::parse(app, argc, argv)) return *code;
  if (jobs.size() != 1)
    return cli::usage_error(app, "expects exactly one JOB.json, got " +
                                     std::to_string(jobs.size()) + " arguments");
  if (out.empty()) return cli::usage_error(app, "--out: is required");
  const std::string& job_path = jobs[0];
  const bool with_init = app.count("--init") > 0;
  sj::log::init("shearjam-worker");

  auto spec = read_job_file(job_path, with_init);
  if (!spec) return failure(spec.error().message);

  dem::RunConfig config = spec::to_run_config(spec.value());
  config.threads = threads;
  if (with_init) {
    auto init = load_init_config(init_path, job_path, spec.value());
    if (!init) return failure(init.error().message);
    config.init = std::move(init).value();
  }

  h5::Provenance prov = build_provenance();
  prov.worker = "local";
  prov.threads = threads;
  prov.started = iso_utc_now();
  util::reserve_heap(dem::run_heap_bytes(config.N));  // first touches in huge pages
  dem::RunOutcome outcome = dem::run_simulation(config);
  prov.finished = iso_utc_now();
  prov.threads = outcome.summary.threads;  // what ran (engine_threads), not what was asked
  if (outcome.summary.threads < threads)
    spdlog::info("--threads {}: the engine used {} (system size, {} usable CPUs)", threads,
                 outcome.summary.threads, dem::usable_cpus());
  if (outcome.status != dem::RunOutcome::Status::kDone) {
    // Nothing is written: an old RESULT.h5 stays as it was, and no partial file appears.
    return failure(
        "job failed, no result written: " +
        (outcome.error.empty() ? std::string("run ended without finishing") : outcome.error));
  }
  try {
    h5::write_result(out, outcome.final_state, outcome.series, outcome.summary,
                     spec::to_json(spec.value()).dump(), spec.value().strain_transient, prov);
  } catch (const h5::H5Error& e) {
    return failure(e.what());
  }
  nlohmann::ordered_json j = spec::run_summary_json(outcome.summary);
  j["provenance"] = provenance_json(prov);
  j["out"] = out;
  std::printf("%s\n", j.dump().c_str());
  spdlog::info("{} done in {:.3f} s ({} steps, {} threads)", job_path, outcome.summary.wall_seconds,
               outcome.summary.steps, outcome.summary.threads);
  return 0;
}

}  // namespace sj::worker
