// Q(a, x) by its power series below x = a + 1 and by the Lentz continued fraction above, the
// split where each converges fast; both to about 1e-14 relative.
#include "common/fit/chi2_tail.hpp"

#include <cmath>
#include <limits>

namespace sj::fit {
namespace {

constexpr double kEps = 1e-15;
constexpr int kMaxTerms = 10000;

// P(a, x) = x^a e^-x / Gamma(a + 1) * sum_n x^n / ((a + 1) ... (a + n)).
double lower_series(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < kMaxTerms; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * kEps) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Q(a, x) = e^-x x^a / Gamma(a) * 1 / (x + 1 - a - 1 (1 - a) / (x + 3 - a - ...)).
double upper_fraction(double a, double x) {
  constexpr double kTiny = 1e-300;
  double b = x + 1 - a, c = 1 / kTiny, d = 1 / b, h = d;
  for (int n = 1; n < kMaxTerms; ++n) {
    const double an = -n * (n - a);
    b += 2;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1) < kEps) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double chi2_upper_tail(double chi2, int dof) {
  if (dof <= 0 || !std::isfinite(chi2) || chi2 < 0) return std::numeric_limits<double>::quiet_NaN();
  const double a = 0.5 * dof, x = 0.5 * chi2;
  if (x == 0) return 1.0;
  if (x < a + 1) return 1.0 - lower_series(a, x);
  return upper_fraction(a, x);
}

}  // namespace sj::fit
