// What one core's memory system gives, by working-set size (docs/performance.md "Large N"):
// streaming bandwidth (a loop that reads two arrays and writes one, prefetch-friendly) and load
// latency (a pointer chase through a random cycle of 64-byte lines, nothing to prefetch).
// Prints the machine header and a Markdown table; pin it (taskset -c) for stable numbers.
// usage: sj_bench_memory_hierarchy [--max-kib 262144]
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <random>
#include <vector>

#include "bench/common/machine_info.hpp"
#include "worker/cli/cli.hpp"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// GB/s of b[i] = a[i] * s + b[i] over two arrays of `kib` KiB together (24 bytes moved a step).
double stream_gbs(size_t kib) {
  const size_t n = kib * 1024 / 16;
  std::vector<double> a(n, 1.0), b(n, 2.0);
  const long reps = std::max(3L, long(4e9 / double(n * 16)));
  const auto t0 = std::chrono::steady_clock::now();
  for (long r = 0; r < reps; ++r)
    for (size_t i = 0; i < n; ++i) b[i] = a[i] * 1.0000001 + b[i];
  const double sec = seconds_since(t0);
  if (b[n / 2] < 0) std::printf("(impossible)\n");  // keeps the loop
  return double(reps) * double(n) * 24.0 / sec / 1e9;
}

// ns per dependent load through a random cycle over `kib` KiB of 64-byte lines.
double chase_ns(size_t kib) {
  const size_t lines = kib * 1024 / 64;
  std::vector<size_t> order(lines);
  std::iota(order.begin(), order.end(), size_t(0));
  std::shuffle(order.begin(), order.end(), std::mt19937_64(1));
  std::vector<size_t> next(lines * 8);  // one used slot per 64-byte line
  for (size_t k = 0; k < lines; ++k) next[order[k] * 8] = order[(k + 1) % lines] * 8;
  const long loads = 20000000;
  size_t p = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < loads; ++k) p = next[p];
  const double sec = seconds_since(t0);
  if (p == size_t(-1)) std::printf("(impossible)\n");
  return sec / double(loads) * 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = sj::worker::cli;
  CLI::App app("Streaming bandwidth and load latency by working-set size, one core.",
               "sj_bench_memory_hierarchy");
  cli::configure(app);
  size_t max_kib = 262144;
  app.add_option("--max-kib", max_kib, "largest working set [KiB]")
      ->check(CLI::Range(size_t(64), size_t(1) << 24));
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  sj::bench::print_machine(argc, argv);
  std::printf("| working set [KiB] | stream, 2 reads + 1 write [GB/s] | dependent load [ns] |\n");
  std::printf("|---|---|---|\n");
  for (size_t kib = 32; kib <= max_kib; kib *= 2) {
    std::printf("| %zu | %.1f | %.2f |\n", kib, stream_gbs(kib), chase_ns(kib));
    std::fflush(stdout);
  }
  return 0;
}
