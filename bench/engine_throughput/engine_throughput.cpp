// Times the production SLLOD step loop (sampling every kSampleEvery steps, as in a job) on a state
// read from a LAMMPS data file. Prints one JSON line; bench/engine_throughput/run.py drives it.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/engine_throughput/lammps_data.hpp"
#include "common/dem/dynamics.hpp"
#include "common/dem/evaluate_forces.hpp"
#include "common/dem/run_support.hpp"

using namespace sj::dem;

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: sj_bench_engine DATA_FILE GAMMA_DOT STEPS THREADS [SKIN]\n");
    return 2;
  }
  const std::string path = argv[1];
  const double gdot = std::atof(argv[2]);
  const long steps = std::atol(argv[3]);
  const int threads = std::atoi(argv[4]);
  const double skin = argc > 5 ? std::atof(argv[5]) : kDefaultSkin;
  SystemState s = sj::bench::read_lammps_data(path);
  ContactParams p;
  // Stress of the prepared state with the streaming profile, for the cross-check with LAMMPS.
  auto f0 = evaluate_forces(s, p, gdot);
  if (!f0.ok()) {
    std::fprintf(stderr, "%s\n", f0.error().to_string().c_str());
    return 1;
  }
  Dynamics d;
  if (auto st = load_dynamics(d, s, p, gdot, 0.05, threads, skin); !st.ok()) return 1;
  StepSample sample;
  for (long k = 0; k < 200; ++k) sllod_step(d, nullptr);  // warm-up, as LAMMPS' nwarm
  const auto t0 = std::chrono::steady_clock::now();
  const int64_t builds0 = d.list.builds, prunes0 = d.list.prunes;
  for (long k = 0; k < steps; ++k) {
    const bool take = (k + 1) % kSampleEvery == 0;
    if (!sllod_step(d, take ? &sample : nullptr)) {
      std::fprintf(stderr, "%s\n", d.failure.c_str());
      return 1;
    }
  }
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "{\"N\":%zu,\"threads\":%d,\"steps\":%ld,\"seconds\":%.4f,\"particle_steps_per_s\":%.6g,"
      "\"skin\":%g,\"rebuilds\":%lld,\"prunes\":%lld,\"pairs_per_disk\":%.3f,\"near_pairs_per_disk\":%.3f,"
      "\"S0\":%.8g,\"P0\":%.8g}\n",
      s.size(), threads, steps, sec, double(s.size()) * double(steps) / sec, skin,
      (long long)(d.list.builds - builds0), (long long)(d.list.prunes - prunes0),
      double(d.list.pairs()) / double(s.size()), double(d.list.near_pairs()) / double(s.size()),
      f0.value().S, f0.value().P);
  return 0;
}
