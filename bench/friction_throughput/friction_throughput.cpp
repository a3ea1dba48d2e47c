// Times the production SLLOD loop (sampling every kSampleEvery steps, as a job does) with mu = 0
// and with mu > 0 on the same state read from a LAMMPS data file. One JSON line per run.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/common/sampled_steps.hpp"
#include "bench/common/step_loop_args.hpp"
#include "bench/engine_throughput/lammps_data.hpp"
#include "common/dem/dynamics.hpp"
#include "common/dem/run_support.hpp"
#include "worker/cli/cli.hpp"

using namespace sj::dem;

namespace {

int time_run(const SystemState& s, double mu, double gdot, long steps, int threads) {
  ContactParams p;
  p.mu = mu;
  Dynamics d;
  if (auto st = load_dynamics(d, s, p, gdot, 0.05, threads, kDefaultSkin); !st.ok()) {
    std::fprintf(stderr, "%s\n", st.error().to_string().c_str());
    return 1;
  }
  sllod_steps(d, 200, nullptr);  // warm-up, as LAMMPS' nwarm
  const auto t0 = std::chrono::steady_clock::now();
  if (!sj::bench::sampled_steps(d, steps, kSampleEvery)) {
    std::fprintf(stderr, "%s\n", d.failure.c_str());
    return 1;
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "{\"N\":%zu,\"mu\":%g,\"threads\":%d,\"steps\":%ld,\"seconds\":%.4f,\"particle_steps_per_s\":"
      "%.6g,"
      "\"contacts_with_history\":%zu}\n",
      s.size(), mu, threads, steps, sec, double(s.size()) * double(steps) / sec,
      export_state(d).contacts.size());
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = sj::worker::cli;
  CLI::App app(
      "Times the SLLOD loop with mu = 0 and with MU on one LAMMPS data file; one JSON line "
      "per run.",
      "bench_friction_throughput");
  cli::configure(app);
  sj::bench::StepLoopArgs args;
  double mu = 0;
  sj::bench::add_step_loop_args(app, args);
  app.add_option("MU", mu, "friction coefficient of the second run")
      ->required()
      ->check(cli::finite_number());
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  const SystemState s = sj::bench::read_lammps_data(args.data_file);
  if (int rc = time_run(s, 0.0, args.gamma_dot, args.steps, args.threads); rc != 0) return rc;
  return time_run(s, mu, args.gamma_dot, args.steps, args.threads);
}
