// Fit calibration on synthetic data with the features of real campaigns: for each scenario and
// fit, over many noise seeds, the fraction of fits whose truth lies within 1 and 2 standard
// errors, the fits that failed (not converged: counted as failures, never dropped silently), the
// median bias, the fraction flagged unstable by the window scan, and the time per fit (with its
// scan and profile). Prints a markdown table (docs/fitting.md "Calibration").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "bench/common/machine_info.hpp"
#include "bench/common/whole_number.hpp"
#include "tests/unit/fit/synthetic.hpp"
#include "worker/cli/cli.hpp"

namespace {

using namespace sj::fit;
using Truths = std::vector<std::pair<std::string, double>>;

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

// One row per parameter; the scenario's failures and unstable fraction on its first row.
void report(const std::string& scenario, const std::string& fit_label, int seeds,
            const Truths& truths, const std::function<FitResult(uint64_t)>& run) {
  std::vector<std::vector<double>> dev(truths.size()), err(truths.size());
  std::vector<int> in1(truths.size()), in2(truths.size());
  int failed = 0, unstable = 0;
  double seconds = 0;
  for (int s = 1; s <= seeds; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    const FitResult r = run(uint64_t(s));
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    bool ok = r.converged;
    for (const auto& [name, truth] : truths) {
      ok = ok && std::isfinite(testing::param(r, name).stderr_);
    }
    if (!ok) {
      ++failed;
      continue;
    }
    unstable += r.stability && r.stability->unstable;
    for (size_t k = 0; k < truths.size(); ++k) {
      const ParamValue& v = testing::param(r, truths[k].first);
      const double d = v.value - truths[k].second;
      dev[k].push_back(d);
      err[k].push_back(v.stderr_);
      in1[k] += std::fabs(d) < v.stderr_;
      in2[k] += std::fabs(d) < 2 * v.stderr_;
    }
  }
  const int good = seeds - failed;
  for (size_t k = 0; k < truths.size(); ++k) {
    const double bias = median(dev[k]);
    char first[160] = "";
    if (k == 0) {
      std::snprintf(first, sizeof first, "%d/%d | %.2f | %.0f", failed, seeds,
                    good ? double(unstable) / good : NAN, 1e3 * seconds / seeds);
    } else {
      std::snprintf(first, sizeof first, " | | ");
    }
    std::printf("| %s | %s | %s | %.6g | %.3f | %.3f | %+.3g | %+.2f | %s |\n",
                k == 0 ? scenario.c_str() : "", k == 0 ? fit_label.c_str() : "",
                truths[k].first.c_str(), truths[k].second, good ? double(in1[k]) / good : NAN,
                good ? double(in2[k]) / good : NAN, bias, bias / median(err[k]), first);
  }
  std::fflush(stdout);
}

FitOptions scaling(char c, bool corrections = false) {
  FitOptions o;
  o.model = "scaling";
  o.scaling_case = c;
  if (c == 'A') o.phi_J = testing::ScalingTruth{}.phi_J;
  o.corrections = corrections;
  return o;
}

// Jammed-fraction points whose samples come from a persistent chain: each of `samples` blocks
// repeats the previous block's indicator with probability q, else draws afresh. Its correlation
// at lag k is q^k, so the effective count is samples (1 - q) / (1 + q) (given exactly here; the
// engine estimates it from the autocorrelation).
std::vector<Point> correlated_jf_points(uint64_t seed, long long samples, double q,
                                        bool report_effective) {
  const testing::JfTruth t;
  testing::Noise noise(seed);
  std::vector<Point> out = testing::jf_points(t, seed, samples);
  for (Point& p : out) {
    const double f = testing::jf_model(t, p.phi, p.N);
    long long k = 0;
    bool jammed = noise.uniform() < f;
    for (long long i = 0; i < samples; ++i) {
      if (i > 0 && noise.uniform() >= q) jammed = noise.uniform() < f;
      k += jammed;
    }
    p.jammed_fraction = double(k) / double(samples);
    p.samples_effective = report_effective ? double(samples) * (1 - q) / (1 + q) : NAN;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = sj::worker::cli;
  CLI::App app("Fit calibration over many noise seeds; prints a markdown table.",
               "bench_fit_accuracy");
  cli::configure(app);
  int seeds = 200;
  app.add_option("SEEDS", seeds, "noise seeds per scenario and fit")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(1));
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  sj::bench::print_machine(argc, argv);
  std::printf(
      "Gaussian: 0.683 within 1 sigma, 0.954 within 2 sigma. bias/sigma = median bias / "
      "median stderr. unstable: fraction of converged fits flagged by the window scan.\n\n");
  std::printf(
      "| scenario | fit | param | truth | within 1s | within 2s | median bias | bias/s | "
      "failed | unstable | ms/fit |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");

  const testing::JfTruth jt;
  const Truths jf = {{"phi_J", jt.phi_J}, {"alpha", jt.alpha}};
  report("jammed fraction, independent samples (N 1000-8000, 13 phi, 40 samples)",
         "jammed_fraction", seeds, jf,
         [&](uint64_t s) { return fit(testing::jf_points(jt, s), FitOptions{}).value(); });
  report("jammed fraction, correlated samples (120 per point, q = 0.8: n_eff = 13.3)",
         "samples counted as independent", seeds, jf, [&](uint64_t s) {
           return fit(correlated_jf_points(s, 120, 0.8, false), FitOptions{}).value();
         });
  report("", "with samples_effective", seeds, jf, [&](uint64_t s) {
    return fit(correlated_jf_points(s, 120, 0.8, true), FitOptions{}).value();
  });

  const testing::ScalingTruth st;
  const Truths sa = {{"beta", st.beta}, {"y_phi", st.y_phi}, {"y_phi_p", st.y_phi_p}};
  Truths sb = sa;
  sb.insert(sb.begin(), {"phi_J", st.phi_J});
  report("scaling, paper design (7 rates x 8 phi, 3% errors)", "case A", seeds, sa,
         [&](uint64_t s) { return fit(testing::scaling_points(st, s), scaling('A')).value(); });
  report("", "case B", seeds, sb,
         [&](uint64_t s) { return fit(testing::scaling_points(st, s), scaling('B')).value(); });

  testing::ScalingDesign corr;
  corr.c_S = 0.5, corr.c_P = 0.5, corr.omega = 1.0;
  report(
      "corrections to scaling (c_S = c_P = 0.5, omega = 1)", "case B", seeds, sb,
      [&](uint64_t s) { return fit(testing::scaling_points(st, corr, s), scaling('B')).value(); });
  report("", "case B --corrections", seeds, sb, [&](uint64_t s) {
    return fit(testing::scaling_points(st, corr, s), scaling('B', true)).value();
  });

  testing::ScalingDesign rho;
  rho.rho = 0.9;
  report(
      "S, P noise correlated (rho = 0.9)", "case B, S_P_cov not given", seeds, sb,
      [&](uint64_t s) { return fit(testing::scaling_points(st, rho, s), scaling('B')).value(); });
  rho.report_cov = true;
  report("", "case B, S_P_cov given", seeds, sb, [&](uint64_t s) {
    return fit(testing::scaling_points(st, rho, s), scaling('B')).value();
  });

  testing::ScalingDesign noisy;
  noisy.err_scatter = 0.3;
  report("error bars with 30% scatter", "case B", seeds, sb, [&](uint64_t s) {
    return fit(testing::scaling_points(st, noisy, s), scaling('B')).value();
  });

  const testing::ScalingDesign demo = testing::demo_design();
  report(
      "demo design (7 phi 0.80-0.88, 3 rates 1e-4..1e-3, N = 256, 5% errors)", "case B", seeds, sb,
      [&](uint64_t s) { return fit(testing::scaling_points(st, demo, s), scaling('B')).value(); });

  testing::ScalingDesign demo_corr = demo;
  demo_corr.c_S = 0.5, demo_corr.c_P = 0.5;
  report("demo design with corrections (c_S = c_P = 0.5, omega = 1)", "case B", seeds, sb,
         [&](uint64_t s) {
           return fit(testing::scaling_points(st, demo_corr, s), scaling('B')).value();
         });

  const testing::FrictionalTruth ft;
  const Truths fr = {{"y_phi", ft.y_phi}, {"y_phi_p", ft.y_phi_p}, {"B", ft.B}};
  report("frictional (4 mu x 6 phi, 2% errors)", "frictional", seeds, fr, [&](uint64_t s) {
    FitOptions o;
    o.model = "frictional";
    return fit(testing::frictional_points(ft, s), o).value();
  });
  return 0;
}
