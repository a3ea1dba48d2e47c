// Why two threads lose on one system (docs/performance.md "Threads"): each part of a step streams
// its own range of the per-disk arrays, and here that range runs slower while the other core
// streams the other range of the same arrays, though no element is shared. This times a loop
// of the drift's shape (8 arrays, 4 read, 6 written, element-wise) over `n` elements a thread:
//   solo     one thread on arrays of n elements, nothing else running (CPU 0);
//   private  two threads at once, each on arrays of its own (separate allocations);
//   halves   two threads at once on the two adjacent halves of the same arrays (the engine's
//            layout: part 0 rows [0, n), part 1 rows [n, 2n));
//   spaced   as halves, with --gap elements between the halves (so also between the arrays).
// The two threads (pinned to CPUs 0 and 1) start each pass together (a spin barrier, outside the
// timed loop), as the parts of a step do. Prints the machine header and a Markdown table: median
// ns per element on each CPU, and each CPU against itself in the private case.
// usage: sj_bench_shared_stream [--n 2000] [--passes 20000] [--repeats 5] [--gap 32768]
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "bench/common/machine_info.hpp"
#include "worker/cli/cli.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define SJ_RELAX() _mm_pause()
#else
#define SJ_RELAX() std::atomic_signal_fence(std::memory_order_seq_cst)
#endif

namespace {

constexpr int kArrays = 8;

// Sense-reversing spin barrier for two threads (the engine's team spins too).
class SpinBarrier {
 public:
  void arrive_and_wait() {
    const int gen = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == 1) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
    } else {
      while (generation_.load(std::memory_order_acquire) == gen) SJ_RELAX();
    }
  }

 private:
  std::atomic<int> arrived_{0};
  std::atomic<int> generation_{0};
};

// Thread k runs on CPU k in every case, so each column compares one CPU with itself (this VM's
// two CPUs need not be equally fast).
void pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

struct Arrays {
  std::vector<double> v[kArrays];
  explicit Arrays(size_t n) {
    for (auto& a : v) a.assign(n, 1.0);
  }
};

// Seconds spent in the loop over [begin, end), summed over the passes (barrier waits excluded).
double stream(Arrays& a, size_t begin, size_t end, long passes, SpinBarrier* barrier) {
  double* x = a.v[0].data();
  double* y = a.v[1].data();
  double* px = a.v[2].data();
  double* py = a.v[3].data();
  const double* fx = a.v[4].data();
  const double* fy = a.v[5].data();
  double* vx = a.v[6].data();
  double* vy = a.v[7].data();
  double sec = 0;
  for (long p = 0; p < passes; ++p) {
    if (barrier) barrier->arrive_and_wait();
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t i = begin; i < end; ++i) {
      const double ax = fx[i] - 1e-4 * py[i];
      px[i] += 1e-6 * ax;
      py[i] += 1e-6 * fy[i];
      vx[i] = px[i] + 1e-3 * ax;
      vy[i] = py[i] + 1e-3 * fy[i];
      x[i] += 1e-9 * px[i];
      y[i] += 1e-9 * py[i];
    }
    sec += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return sec;
}

struct Pair {
  double first, second;
};

// Two threads: the caller streams (a0, [b0, e0)), a second thread (a1, [b1, e1)).
Pair together(Arrays& a0, size_t b0, size_t e0, Arrays& a1, size_t b1, size_t e1, long passes) {
  SpinBarrier barrier;
  double other = 0;
  std::thread t([&] {
    pin_to(1);
    other = stream(a1, b1, e1, passes, &barrier);
  });
  const double mine = stream(a0, b0, e0, passes, &barrier);
  t.join();
  return {mine, other};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = sj::worker::cli;
  CLI::App app("Two threads streaming the two halves of the same arrays, against private arrays.",
               "sj_bench_shared_stream");
  cli::configure(app);
  size_t n = 2000, gap = 32768;
  long passes = 20000;
  int repeats = 5;
  app.add_option("--n", n, "elements a thread streams (the engine's rows a part)")
      ->check(CLI::Range(size_t(64), size_t(1) << 22));
  app.add_option("--passes", passes, "passes a run")->check(CLI::Range(1L, 100000000L));
  app.add_option("--repeats", repeats, "runs of each case, interleaved")->check(CLI::Range(1, 99));
  app.add_option("--gap", gap, "elements between the halves in the spaced case")
      ->check(CLI::Range(size_t(0), size_t(1) << 24));
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  sj::bench::print_machine(argc, argv);
  pin_to(0);
  std::vector<double> solo, priv0, priv1, half0, half1, spaced0, spaced1;
  for (int r = 0; r < repeats; ++r) {
    {
      Arrays a(n);  // the layout of each private thread's
      solo.push_back(stream(a, 0, n, passes, nullptr));
    }
    {
      Arrays a(n), b(n);
      const Pair p = together(a, 0, n, b, 0, n, passes);
      priv0.push_back(p.first);
      priv1.push_back(p.second);
    }
    {
      Arrays a(2 * n);
      const Pair p = together(a, 0, n, a, n, 2 * n, passes);
      half0.push_back(p.first);
      half1.push_back(p.second);
    }
    {
      Arrays a(2 * n + gap);
      const Pair p = together(a, 0, n, a, n + gap, 2 * n + gap, passes);
      spaced0.push_back(p.first);
      spaced1.push_back(p.second);
    }
  }
  const double per = 1e9 / (double(passes) * double(n));
  // Against the private case: the same two CPUs busy at once, only the layout differs. (Solo is
  // shown as measured; on this VM a CPU alone was not faster than with the other one busy.)
  const double p0 = median(priv0), p1 = median(priv1);
  std::printf(
      "%zu elements a thread, %ld passes, medians of %d interleaved runs; the loop of the "
      "drift's shape, %d arrays\n\n",
      n, passes, repeats, kArrays);
  std::printf(
      "| case | CPU 0 [ns/element] | CPU 1 [ns/element] | CPU 0 vs private | CPU 1 vs "
      "private |\n");
  std::printf("|---|---|---|---|---|\n");
  std::printf("| solo (CPU 0) | %.3f | - | %.2fx | - |\n", median(solo) * per, median(solo) / p0);
  auto row = [&](const char* name, const std::vector<double>& t0, const std::vector<double>& t1) {
    const double m0 = median(t0), m1 = median(t1);
    std::printf("| %s | %.3f | %.3f | %.2fx | %.2fx |\n", name, m0 * per, m1 * per, m0 / p0,
                m1 / p1);
  };
  row("private arrays", priv0, priv1);
  row("adjacent halves of the same arrays", half0, half1);
  char spaced[96];
  std::snprintf(spaced, sizeof spaced, "halves %zu elements apart", gap);
  row(spaced, spaced0, spaced1);
  return 0;
}
