// What one OpenMP fork/join and one barrier cost on this machine: the price the engine pays per
// parallel region (two a step) and per barrier (docs/performance.md "Threads"). Each is timed
// over many empty repetitions, in rounds, and the median round is reported with the machine
// header. usage: sj_bench_omp_overhead [--threads 2] [--repeats 100000] [--rounds 7]
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "bench/common/machine_info.hpp"
#include "bench/common/whole_number.hpp"
#include "worker/cli/cli.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Microseconds per empty parallel region of `threads` threads.
double fork_join_us(int threads, long repeats) {
  int sink = 0;
  const double t0 = omp_get_wtime();
  for (long k = 0; k < repeats; ++k) {
#pragma omp parallel num_threads(threads) reduction(+ : sink)
    sink += omp_get_thread_num();
  }
  const double t1 = omp_get_wtime();
  if (sink < 0) std::printf("%d\n", sink);  // keeps the regions
  return (t1 - t0) / double(repeats) * 1e6;
}

// Microseconds per barrier inside one region of `threads` threads.
double barrier_us(int threads, long repeats) {
  double t0 = 0, t1 = 0;
#pragma omp parallel num_threads(threads)
  {
#pragma omp barrier
#pragma omp master
    t0 = omp_get_wtime();
    for (long k = 0; k < repeats; ++k) {
#pragma omp barrier
    }
#pragma omp master
    t1 = omp_get_wtime();
  }
  return (t1 - t0) / double(repeats) * 1e6;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Cost of one OpenMP fork/join and one barrier.", "sj_bench_omp_overhead");
  sj::worker::cli::configure(app);
  long threads = 2, repeats = 100000, rounds = 7;
  app.add_option("--threads", threads, "threads per region")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(1));
  app.add_option("--repeats", repeats, "regions or barriers per round")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(1));
  app.add_option("--rounds", rounds, "rounds (the median is reported)")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(1));
  if (const auto rc = sj::worker::cli::parse(app, argc, argv)) return *rc;
  sj::bench::print_machine(argc, argv);
  std::vector<double> fj, bar;
  for (long r = 0; r < rounds; ++r) {
    fj.push_back(fork_join_us(int(threads), repeats));
    bar.push_back(barrier_us(int(threads), repeats));
  }
  std::printf("\n| threads | fork/join [us] | barrier [us] |\n|---|---|---|\n");
  std::printf("| %ld | %.2f | %.2f |\n", threads, median(fj), median(bar));
  return 0;
}
