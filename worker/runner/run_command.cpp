// `shearjam-worker run JOB.json --out RESULT.h5 [--threads T] [--init CONFIG.h5]`: one job in this
// process, result written as spec/interfaces.md's HDF5 layout, one-line JSON summary on stdout.
#include <cstdio>
#include <nlohmann/json.hpp>

#include <string>

#include "common/dem/run.hpp"
#include "common/h5/h5_layout.hpp"
#include "common/spec/job_spec.hpp"
#include "common/spec/run_summary_json.hpp"
#include "worker/commands.hpp"
#include "worker/runner/args.hpp"
#include "worker/runner/init_config.hpp"
#include "worker/runner/job_file.hpp"

namespace sj::worker {
namespace {

const char* kRunUsage =
    "usage: shearjam-worker run JOB.json --out RESULT.h5 [--threads T] [--init CONFIG.h5]\n"
    "Runs one job (spec/interfaces.md \"Job specification\") and writes RESULT.h5 (docs/hdf5.md).\n"
    "  --threads T       OpenMP threads (default 1; results do not depend on T)\n"
    "  --init CONFIG.h5  start from CONFIG.h5's /config (any N >= 2 and diameters; the job's N\n"
    "                    and phi must match the file); a result file continues that run\n"
    "Prints {\"S\":..,\"S_err\":..,\"P\":..,...,\"out\":\"RESULT.h5\"} on stdout. Exit 0 ok, 1 "
    "failure,\n"
    "2 bad usage.\n";

int usage_error(const Error& e) {
  std::fprintf(stderr, "shearjam-worker run: %s (try --help)\n", e.to_string().c_str());
  return 2;
}

int failure(const std::string& msg) {
  std::fprintf(stderr, "shearjam-worker run: %s\n", msg.c_str());
  return 1;
}


nlohmann::ordered_json summary_with_out(const dem::RunSummary& s, const std::string& out) {
  nlohmann::ordered_json j = spec::run_summary_json(s);
  j["out"] = out;
  return j;
}

}  // namespace

int cmd_run(int argc, char** argv) {
  auto parsed = parse_args(argc, argv, {"--out", "--threads", "--init"}, {"--help"});
  if (!parsed) return usage_error(parsed.error());
  const ParsedArgs& args = parsed.value();
  if (args.has("--help")) {
    std::fputs(kRunUsage, stdout);
    return 0;
  }
  if (args.positional.size() != 1)
    return usage_error(Error{"", "expects exactly one JOB.json, got " +
                                     std::to_string(args.positional.size()) + " arguments"});
  const std::string job_path = args.positional[0];
  const auto out = args.value("--out");
  if (!out || out->empty()) return usage_error(Error{"--out", "is required"});
  int64_t threads = 1;
  if (auto t = args.value("--threads")) {
    auto v = parse_int_arg("--threads", *t, 1, 1024);
    if (!v) return usage_error(v.error());
    threads = v.value();
  }
  const auto init_path = args.value("--init");

  auto spec = read_job_file(job_path, init_path.has_value());
  if (!spec) return failure(spec.error().message);

  dem::RunConfig config = spec::to_run_config(spec.value());
  config.threads = int(threads);
  if (init_path) {
    auto init = load_init_config(*init_path, job_path, spec.value());
    if (!init) return failure(init.error().message);
    config.init = std::move(init).value();
  }

  dem::RunOutcome outcome = dem::run_simulation(config);
  if (outcome.status != dem::RunOutcome::Status::kDone) {
    // Nothing is written: an old RESULT.h5 stays as it was, and no partial file appears.
    return failure(
        "job failed, no result written: " +
        (outcome.error.empty() ? std::string("run ended without finishing") : outcome.error));
  }
  try {
    h5::write_result(*out, outcome.final_state, outcome.series, outcome.summary,
                     spec::to_json(spec.value()).dump(), spec.value().strain_transient);
  } catch (const h5::H5Error& e) {
    return failure(e.what());
  }
  std::printf("%s\n", summary_with_out(outcome.summary, *out).dump().c_str());
  return 0;
}

}  // namespace sj::worker
