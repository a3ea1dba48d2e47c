// QS speed/accuracy table: steady-state S, P, jammed_fraction, relaxation steps and wall time per
// (dgamma, e_th, relax) at one state point; optionally the slow-SLLOD reference. Prints Markdown.
#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include "bench/common/machine_info.hpp"
#include "common/dem/run.hpp"

using namespace sj::dem;

namespace {

using sj::bench::print_machine;

}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr,
                 "usage: bench_qs_accuracy N PHI MU STRAIN_MEASURE SEEDS [DGAMMAS=1e-6,1e-5,1e-4] "
                 "[ETHS=1e-7,1e-9] [SL_GDOT]\n");
    return 2;
  }
  const int64_t N = std::atoll(argv[1]);
  const double phi = std::atof(argv[2]), mu = std::atof(argv[3]), strain = std::atof(argv[4]);
  const int seeds = std::atoi(argv[5]);
  auto list = [](const char* s) {
    std::vector<double> v;
    for (const char* p = s; *p;) {
      char* end;
      v.push_back(std::strtod(p, &end));
      p = *end ? end + 1 : end;
    }
    return v;
  };
  const auto dgammas = list(argc > 6 ? argv[6] : "1e-6,1e-5,1e-4");
  const auto eths = list(argc > 7 ? argv[7] : "1e-7,1e-9");
  const double sl_gdot = argc > 8 ? std::atof(argv[8]) : 0.0;
  print_machine(argc, argv);
  std::printf("N = %lld, phi = %g, mu = %g, transient = measured strain = %g, %d seeds, 20 blocks each\n\n",
              (long long)N, phi, mu, strain, seeds);
  std::printf("| method | dgamma or gdot | e_th | S | P | jammed_fraction (samples) | MD steps | wall s |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  auto base = [&](uint64_t seed) {
    RunConfig c;
    c.N = N;
    c.phi = phi;
    c.seed = seed;
    c.contact.mu = mu;
    c.strain_transient = strain;
    c.strain_measure = strain;
    c.series_blocks = 20;
    return c;
  };
  struct Acc {
    double S = 0, S2 = 0, P = 0, jf = 0, wall = 0;
    int64_t steps = 0, samples = 0;
    int runs = 0;
    std::string error;
  };
  auto report = [&](const char* method, double rate, double eth, const Acc& a) {
    if (!a.error.empty()) {
      std::printf("| %s | %g | %g | failed: %s |\n", method, rate, eth, a.error.c_str());
      return;
    }
    const double n = a.runs, mean = a.S / n;
    const double err = n > 1 ? std::sqrt(std::max(0.0, a.S2 / n - mean * mean) / (n - 1)) : 0.0;
    std::printf("| %s | %g | %g | %.4g +- %.2g | %.4g | %.3f (%lld) | %lld | %.1f |\n", method, rate, eth, mean,
                err, a.P / n, a.jf / n, (long long)a.samples, (long long)a.steps, a.wall);
    std::fflush(stdout);
  };
  for (double dg : dgammas) {
    for (double eth : eths) {
      for (Relaxation relax : {Relaxation::kDamped, Relaxation::kFire}) {
        Acc a;
        for (int s = 0; s < seeds; ++s) {
          RunConfig c = base(uint64_t(s + 1));
          c.method = Method::kQuasiStatic;
          c.qs.dgamma = dg;
          c.qs.e_th = eth;
          c.qs.relax = relax;
          const auto out = run_simulation(c);
          if (out.status != RunOutcome::Status::kDone) {
            a.error = out.error;
            break;
          }
          a.S += out.summary.S.mean;
          a.S2 += out.summary.S.mean * out.summary.S.mean;
          a.P += out.summary.P.mean;
          a.jf += *out.summary.jammed_fraction;
          a.samples += out.summary.jammed_samples;
          a.steps += out.summary.steps;
          a.wall += out.summary.wall_seconds;
          ++a.runs;
        }
        report(relax == Relaxation::kFire ? "QS fire" : "QS damped", dg, eth, a);
      }
    }
  }
  if (sl_gdot > 0) {
    Acc a;
    for (int s = 0; s < seeds; ++s) {
      RunConfig c = base(uint64_t(s + 1));
      c.gamma_dot = sl_gdot;
      const auto out = run_simulation(c);
      if (out.status != RunOutcome::Status::kDone) {
        a.error = out.error;
        break;
      }
      a.S += out.summary.S.mean;
      a.S2 += out.summary.S.mean * out.summary.S.mean;
      a.P += out.summary.P.mean;
      a.steps += out.summary.steps;
      a.wall += out.summary.wall_seconds;
      ++a.runs;
    }
    report("SL", sl_gdot, 0, a);
  }
  return 0;
}
