// Fit calibration benchmark: over many noise seeds per model, the fraction of fits within 1 and
// beyond 3 standard errors of the truth, the convergence rate and the time per fit.
#include <sys/utsname.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <functional>
#include <string>

#include "bench/common/machine_info.hpp"
#include "tests/unit/fit/synthetic.hpp"

namespace {

using namespace sj::fit;
using Truths = std::vector<std::pair<std::string, double>>;

using sj::bench::print_machine;

void report(const char* title, int seeds, const Truths& truths,
            const std::function<FitResult(uint64_t)>& run) {
  std::map<std::string, int> in1, out3;
  int converged = 0;
  double seconds = 0;
  for (int s = 1; s <= seeds; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    const FitResult r = run(uint64_t(s));
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!r.converged) continue;
    ++converged;
    for (const auto& [name, truth] : truths) {
      const ParamValue& v = testing::param(r, name);
      const double z = std::fabs(v.value - truth) / v.stderr_;
      in1[name] += z < 1;
      out3[name] += z > 3;
    }
  }
  std::printf("%s: %d seeds, %d converged, %.2f ms per fit\n", title, seeds, converged,
              1e3 * seconds / seeds);
  std::printf("  %-12s %10s %10s\n", "param", "within 1s", "beyond 3s");
  for (const auto& [name, truth] : truths) {
    std::printf("  %-12s %10.3f %10.3f\n", name.c_str(), double(in1[name]) / converged,
                double(out3[name]) / converged);
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 400;
  print_machine(argc, argv);
  std::printf("(Gaussian: 0.683 within 1 sigma, 0.0027 beyond 3 sigma)\n\n");

  const testing::JfTruth jt;
  report("jammed_fraction (N 1000-8000, 13 phi each, 40 samples)", seeds,
         {{"phi_J", jt.phi_J}, {"alpha", jt.alpha}, {"b", jt.b}, {"dx", jt.dx}}, [&](uint64_t s) {
           FitOptions o;
           return fit(testing::jf_points(jt, s), o).value();
         });

  const testing::ScalingTruth st;
  const Truths scaling = {{"beta", st.beta}, {"y_phi", st.y_phi}, {"y_phi_p", st.y_phi_p},
                          {"S0", st.S0},     {"P0", st.P0},       {"A_s", st.A_s},
                          {"A_p", st.A_p},   {"B_s", st.B_s},     {"B_p", st.B_p}};
  for (char c : {'A', 'B'}) {
    Truths t = scaling;
    if (c == 'B') t.insert(t.begin(), {"phi_J", st.phi_J});
    report(c == 'A' ? "scaling case A (7 rates x 8 phi, 3% errors)" : "scaling case B", seeds, t,
           [&](uint64_t s) {
             FitOptions o;
             o.model = "scaling";
             o.scaling_case = c;
             if (c == 'A') o.phi_J = st.phi_J;
             return fit(testing::scaling_points(st, s), o).value();
           });
  }

  const testing::FrictionalTruth ft;
  Truths fr = {{"y_phi", ft.y_phi}, {"y_phi_p", ft.y_phi_p}, {"B", ft.B}};
  const char* labels[] = {"0.2", "0.4", "0.8", "2"};
  for (size_t m = 0; m < ft.mu.size(); ++m) {
    fr.push_back({std::string("phi_S@") + labels[m], ft.phi_S[m]});
    fr.push_back({std::string("A@") + labels[m], ft.A[m]});
  }
  report("frictional (4 mu x 6 phi, 2% errors)", seeds, fr, [&](uint64_t s) {
    FitOptions o;
    o.model = "frictional";
    return fit(testing::frictional_points(ft, s), o).value();
  });
  return 0;
}
