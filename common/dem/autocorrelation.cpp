// Integrated autocorrelation time with automatic windowing (autocorrelation.hpp).
#include "common/dem/autocorrelation.hpp"

#include <algorithm>
#include <cmath>

namespace sj::dem {

std::optional<double> integrated_autocorrelation_time(const std::vector<double>& x) {
  const size_t n = x.size();
  if (n < 4) return std::nullopt;
  double mean = 0;
  for (double v : x) mean += v;
  mean /= double(n);
  double c0 = 0;
  for (double v : x) c0 += (v - mean) * (v - mean);
  c0 /= double(n);
  if (!(c0 > 0)) return std::nullopt;
  constexpr double kWindow = 5.0;
  double tau = 0.5;
  for (size_t t = 1; t < n / 2; ++t) {
    double ct = 0;
    for (size_t k = 0; k + t < n; ++k) ct += (x[k] - mean) * (x[k + t] - mean);
    ct /= double(n);
    tau += ct / c0;
    if (double(t) >= kWindow * tau) break;
  }
  return std::max(tau, 0.5);
}

double effective_samples(const std::vector<std::vector<double>>& series) {
  if (series.empty() || series.front().empty()) return 0.0;
  const double n = double(series.front().size());
  double tau = 0;
  for (const auto& s : series) {
    if (auto t = integrated_autocorrelation_time(s)) tau = std::max(tau, *t);
  }
  if (tau == 0) return n;
  return std::clamp(n / (2.0 * tau), 1.0, n);
}

}  // namespace sj::dem
