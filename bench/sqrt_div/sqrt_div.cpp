// Throughput of the square root and division a contact pair needs (1 / sqrt(r2)), scalar and in
// the SSE2, AVX2 and AVX-512 widths the force kernel's math stage uses (docs/performance.md "The
// kernel"): why the kernel moved them into a vector loop. Prints the machine header and ns per
// pair for each width the CPU runs. usage: sj_bench_sqrt_div [--pairs 4096] [--rounds 20000]
#include <immintrin.h>

#include <chrono>
#include <cstdio>
#include <vector>

#include "bench/common/machine_info.hpp"
#include "bench/common/whole_number.hpp"
#include "worker/cli/cli.hpp"

namespace {

// Explicit scalar instructions, so the compiler cannot vectorize the baseline.
void scalar(const double* a, double* out, int n) {
  for (int i = 0; i < n; ++i) {
    const __m128d d = _mm_sqrt_sd(_mm_setzero_pd(), _mm_set_sd(a[i]));
    out[i] = _mm_cvtsd_f64(_mm_div_sd(_mm_set_sd(1.0), d));
  }
}

void sse2(const double* a, double* out, int n) {
  for (int i = 0; i + 2 <= n; i += 2)
    _mm_storeu_pd(out + i, _mm_div_pd(_mm_set1_pd(1.0), _mm_sqrt_pd(_mm_loadu_pd(a + i))));
}

__attribute__((target("avx2"))) void avx2(const double* a, double* out, int n) {
  for (int i = 0; i + 4 <= n; i += 4)
    _mm256_storeu_pd(out + i,
                     _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_sqrt_pd(_mm256_loadu_pd(a + i))));
}

// GCC 12 reports its own _mm512_sqrt_pd (an undefined pass-through operand) as maybe uninitialized.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f"))) void avx512(const double* a, double* out, int n) {
  for (int i = 0; i + 8 <= n; i += 8)
    _mm512_storeu_pd(out + i,
                     _mm512_div_pd(_mm512_set1_pd(1.0), _mm512_sqrt_pd(_mm512_loadu_pd(a + i))));
}
#pragma GCC diagnostic pop

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Throughput of sqrt + division per pair, scalar and by vector width.",
               "sj_bench_sqrt_div");
  sj::worker::cli::configure(app);
  long pairs = 4096, rounds = 20000;
  app.add_option("--pairs", pairs, "values per round (in L1)")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(8));
  app.add_option("--rounds", rounds, "rounds timed")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(1));
  if (const auto rc = sj::worker::cli::parse(app, argc, argv)) return *rc;
  sj::bench::print_machine(argc, argv);
  const int n = int(pairs / 8 * 8);
  std::vector<double> a(n), out(n);
  for (int i = 0; i < n; ++i) a[i] = 0.8 + 1e-4 * i;  // squared distances near contact
  __builtin_cpu_init();
  struct Width {
    const char* name;
    void (*run)(const double*, double*, int);
    bool runs;
  };
  const Width widths[] = {{"scalar", scalar, true},
                          {"sse2", sse2, true},
                          {"avx2", avx2, bool(__builtin_cpu_supports("avx2"))},
                          {"avx512", avx512, bool(__builtin_cpu_supports("avx512f"))}};
  std::printf("| width | ns per pair (1 / sqrt) |\n|---|---|\n");
  for (const Width& w : widths) {
    if (!w.runs) {
      std::printf("| %s | not supported by this CPU |\n", w.name);
      continue;
    }
    double check = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (long r = 0; r < rounds; ++r) {
      w.run(a.data(), out.data(), n);
      check += out[r % n];
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("| %s | %.3f |\n", w.name, s / (double(rounds) * n) * 1e9);
    if (check == 0) return 1;  // keeps the loops from being optimized away
  }
  return 0;
}
