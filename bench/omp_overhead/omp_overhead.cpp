// What one OpenMP fork/join and one barrier cost on this machine, against one job of the engine's
// thread team (common/dem/thread_team.hpp, which replaced the OpenMP regions of the step loop;
// docs/performance.md "Threads"), and how long the team's idle helpers spin before they sleep. Each
// is timed over many empty repetitions, in rounds, and the median round is reported with the
// machine header. usage: sj_bench_omp_overhead [--threads 2] [--repeats 100000] [--rounds 7]
#include <omp.h>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cstdio>
#include <vector>

#include "bench/common/machine_info.hpp"
#include "bench/common/whole_number.hpp"
#include "common/dem/thread_team.hpp"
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

// Microseconds per empty job of a thread team of `threads` threads.
double team_job_us(sj::dem::ThreadTeam& team, long repeats) {
  std::vector<long> sink(team.size(), 0);
  const double t0 = omp_get_wtime();
  for (long k = 0; k < repeats; ++k) team.run(team.size(), [&](int t) { ++sink[t]; });
  return (omp_get_wtime() - t0) / double(repeats) * 1e6;
}

// Microseconds an idle team helper spins before it sleeps (the team's x86 pause loop; 0 where
// the team does not pause).
double spin_budget_us() {
#if defined(__x86_64__)
  const double t0 = omp_get_wtime();
  for (int k = 0; k < sj::dem::ThreadTeam::kSpinsBeforeSleep; ++k) _mm_pause();
  return (omp_get_wtime() - t0) * 1e6;
#else
  return 0.0;
#endif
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
  std::vector<double> fj, bar, job, spin;
  sj::dem::ThreadTeam team{int(threads)};
  for (long r = 0; r < rounds; ++r) {
    fj.push_back(fork_join_us(int(threads), repeats));
    bar.push_back(barrier_us(int(threads), repeats));
    job.push_back(team_job_us(team, repeats));
    spin.push_back(spin_budget_us());
  }
  std::printf(
      "\n| threads | OpenMP fork/join [us] | OpenMP barrier [us] | thread team job [us] |\n");
  std::printf("|---|---|---|---|\n| %ld | %.2f | %.2f | %.2f |\n", threads, median(fj), median(bar),
              median(job));
  std::printf("\nan idle helper spins %d pauses, %.0f us, before it sleeps\n",
              sj::dem::ThreadTeam::kSpinsBeforeSleep, median(spin));
  return 0;
}
