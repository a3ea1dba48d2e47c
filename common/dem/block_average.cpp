// Flyvbjerg-Petersen blocking (J. Chem. Phys. 91, 461 (1989)) with a plateau rule.
#include "common/dem/block_average.hpp"

#include <algorithm>
#include <cmath>

namespace sj::dem {

Estimate blocking_estimate(const std::vector<double>& values) {
  Estimate e;
  e.samples = int64_t(values.size());
  if (values.empty()) return e;
  double sum = 0;
  for (double v : values) sum += v;
  e.mean = sum / double(values.size());
  if (values.size() < 2) return e;

  struct Level { double err, err_of_err; size_t n; };
  std::vector<Level> levels;
  std::vector<double> x = values;
  while (x.size() >= 2) {
    const size_t n = x.size();
    double m = 0;
    for (double v : x) m += v;
    m /= double(n);
    double c0 = 0;
    for (double v : x) c0 += (v - m) * (v - m);
    c0 /= double(n);
    const double err = std::sqrt(c0 / double(n - 1));
    levels.push_back({err, err / std::sqrt(2.0 * double(n - 1)), n});
    std::vector<double> half(n / 2);
    for (size_t k = 0; k < n / 2; ++k) half[k] = 0.5 * (x[2 * k] + x[2 * k + 1]);
    x.swap(half);
  }
  for (size_t k = 0; k + 2 < levels.size(); ++k) {
    if (levels[k + 2].n < 4) break;
    const bool flat1 = levels[k + 1].err <= levels[k].err + levels[k + 1].err_of_err;
    const bool flat2 = levels[k + 2].err <= levels[k].err + levels[k + 2].err_of_err;
    if (flat1 && flat2) {
      e.err = std::max({levels[k].err, levels[k + 1].err});
      e.err_reliable = true;
      return e;
    }
  }
  for (const auto& l : levels) {
    if (l.n >= 4) e.err = std::max(e.err, l.err);
  }
  if (e.err == 0) e.err = levels.front().err;
  e.err_reliable = false;
  return e;
}

}  // namespace sj::dem
