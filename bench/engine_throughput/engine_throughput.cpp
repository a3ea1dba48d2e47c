// Times the production SLLOD step loop (sampling every kSampleEvery steps, as in a job) on a state
// read from a LAMMPS data file. Prints one JSON line; bench/engine_throughput/run.py drives it.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/common/sampled_steps.hpp"
#include "bench/common/step_loop_args.hpp"
#include "bench/engine_throughput/lammps_data.hpp"
#include "common/dem/dynamics.hpp"
#include "common/dem/evaluate_forces.hpp"
#include "common/dem/run_support.hpp"
#include "worker/cli/cli.hpp"

using namespace sj::dem;

namespace {

// The state repeated k x k times in a box k times as wide.
SystemState tiled(const SystemState& one, int k) {
  if (k == 1) return one;
  SystemState s = one;
  s.L = one.L * k;
  s.x.clear();
  s.y.clear();
  s.px.clear();
  s.py.clear();
  s.omega.clear();
  s.diameter.clear();
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b)
      for (size_t i = 0; i < one.size(); ++i) {
        s.x.push_back(one.x[i] + a * one.L);
        s.y.push_back(one.y[i] + b * one.L);
        s.px.push_back(one.px[i]);
        s.py.push_back(one.py[i]);
        s.omega.push_back(one.omega[i]);
        s.diameter.push_back(one.diameter[i]);
      }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = sj::worker::cli;
  CLI::App app("Times the production SLLOD step loop on a LAMMPS data file; prints one JSON line.",
               "sj_bench_engine");
  cli::configure(app);
  sj::bench::StepLoopArgs args;
  double skin = kDefaultSkin;
  sj::bench::add_step_loop_args(app, args);
  app.add_option("SKIN", skin, "neighbour list skin")
      ->capture_default_str()
      ->check(cli::finite_number());
  int tile = 1;
  app.add_option("--tile", tile,
                 "run the state tiled K x K (a periodic state at strain 0 tiles "
                 "exactly: the way to a million disks)")
      ->check(CLI::Range(1, 64));
  long sample_every = kSampleEvery;
  app.add_option("--sample-every", sample_every,
                 "take a sample every K steps (a job's interval by default; 0: never), to time a "
                 "sampled step against an unsampled one")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(0));
  int parts = 0;
  app.add_option("--parts", parts,
                 "row ranges (parts) of the force loop, if not one per thread: with THREADS 1 the "
                 "parts run one after another on one thread, the way to time a 2-thread run's "
                 "parts without the second core")
      ->check(CLI::Range(1, 64));
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  const std::string& path = args.data_file;
  const double gdot = args.gamma_dot;
  const long steps = args.steps;
  const int threads = args.threads;
  SystemState s = tiled(sj::bench::read_lammps_data(path), tile);
  ContactParams p;
  // Stress of the prepared state with the streaming profile, for the cross-check with LAMMPS.
  auto f0 = evaluate_forces(s, p, gdot);
  if (!f0.ok()) {
    std::fprintf(stderr, "%s\n", f0.error().to_string().c_str());
    return 1;
  }
  Dynamics d;
  if (auto st = load_dynamics(d, s, p, gdot, 0.05, threads, skin); !st.ok()) return 1;
  if (parts > 0 && parts != d.list.partitions) {
    d.list.partitions = parts;  // the list's ranges and cross pairs follow at this rebuild
    if (auto st = rebuild_list(d); !st.ok() || !refresh_forces(d, nullptr).ok()) return 1;
  }
  sllod_steps(d, 200, nullptr);  // warm-up, as LAMMPS' nwarm
  const auto t0 = std::chrono::steady_clock::now();
  const int64_t builds0 = d.list.builds, prunes0 = d.list.prunes;
  if (!sj::bench::sampled_steps(d, steps, sample_every)) {
    std::fprintf(stderr, "%s\n", d.failure.c_str());
    return 1;
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double n = double(s.size());
  std::printf(
      "{\"N\":%zu,\"threads\":%d,\"parts\":%d,\"steps\":%ld,\"seconds\":%.4f,"
      "\"particle_steps_per_s\":%.6g,\"sample_every\":%ld,\"skin\":%g,\"rebuilds\":%lld,"
      "\"prunes\":%lld,\"pairs_per_disk\":%.3f,\"near_pairs_per_disk\":%.3f,"
      "\"cross_pairs\":%zu,\"S0\":%.8g,\"P0\":%.8g}\n",
      s.size(), threads, d.list.partitions, steps, sec, n * double(steps) / sec, sample_every, skin,
      (long long)(d.list.builds - builds0), (long long)(d.list.prunes - prunes0),
      double(d.list.pairs()) / n, double(d.list.near_pairs()) / n, d.list.cross_pair.size(),
      f0.value().S, f0.value().P);
  return 0;
}
