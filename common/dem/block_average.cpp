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
      e.level = levels[k + 1].err > levels[k].err ? int(k + 1) : int(k);
      e.err_reliable = true;
      return e;
    }
  }
  for (size_t k = 0; k < levels.size(); ++k) {
    if (levels[k].n >= 4 && levels[k].err > e.err) {
      e.err = levels[k].err;
      e.level = int(k);
    }
  }
  if (e.err == 0) e.err = levels.front().err;
  e.err_reliable = false;
  return e;
}

}  // namespace sj::dem

namespace sj::dem {

double blocking_covariance(const std::vector<double>& a, const std::vector<double>& b,
                           const Estimate& ea, const Estimate& eb) {
  if (a.size() != b.size() || a.size() < 2 || !(ea.err > 0) || !(eb.err > 0)) return 0.0;
  std::vector<double> x = a, y = b;
  const int level = std::max(ea.level, eb.level);
  for (int l = 0; l < level && x.size() >= 4; ++l) {
    std::vector<double> hx(x.size() / 2), hy(y.size() / 2);
    for (size_t k = 0; k < hx.size(); ++k) {
      hx[k] = 0.5 * (x[2 * k] + x[2 * k + 1]);
      hy[k] = 0.5 * (y[2 * k] + y[2 * k + 1]);
    }
    x.swap(hx);
    y.swap(hy);
  }
  const double n = double(x.size());
  double mx = 0, my = 0;
  for (size_t k = 0; k < x.size(); ++k) {
    mx += x[k];
    my += y[k];
  }
  mx /= n;
  my /= n;
  double sxx = 0, syy = 0, sxy = 0;
  for (size_t k = 0; k < x.size(); ++k) {
    sxx += (x[k] - mx) * (x[k] - mx);
    syy += (y[k] - my) * (y[k] - my);
    sxy += (x[k] - mx) * (y[k] - my);
  }
  if (!(sxx > 0) || !(syy > 0)) return 0.0;
  const double rho = sxy / std::sqrt(sxx * syy);
  return rho * ea.err * eb.err;
}

}  // namespace sj::dem
