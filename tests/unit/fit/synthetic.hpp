// Synthetic points drawn from each fit model with known parameters (spec/model.md's paper values)
// and seeded noise, plus helpers to read a FitResult by parameter name.
#pragma once
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "common/fit/fit.hpp"

namespace sj::fit::testing {

// Normal and uniform deviates from mt19937_64 (whose output the standard fixes), so the data are
// the same on every platform.
class Noise {
 public:
  explicit Noise(uint64_t seed) : rng_(seed) {}
  double uniform() { return double(rng_() >> 11) * (1.0 / 9007199254740992.0); }
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
  }
  long long binomial(long long n, double p) {
    long long k = 0;
    for (long long i = 0; i < n; ++i) k += uniform() < p;
    return k;
  }

 private:
  std::mt19937_64 rng_;
};

inline double box_side(double phi, long long N) {
  return std::sqrt(double(N) * (M_PI / 4) * ((0.49 + 0.64 + 0.81 + 1.0) / 4) / phi);
}

struct JfTruth {
  double phi_J = 0.8425, alpha = 1.0, b = 0.0079, dx = 0.042;
};

inline double jf_model(const JfTruth& t, double phi, long long N) {
  return 0.5 * (1 + std::tanh(((phi - t.phi_J) * std::pow(box_side(phi, N), t.alpha) + t.b) / t.dx));
}

// Each N gets a phi grid spanning its own transition (+/- 3 widths), as a real campaign would.
inline std::vector<Point> jf_points(const JfTruth& t, uint64_t seed, long long samples = 40,
                                    std::vector<long long> sizes = {1000, 2000, 4000, 8000},
                                    int per_size = 13) {
  Noise noise(seed);
  std::vector<Point> out;
  for (long long N : sizes) {
    const double L = box_side(t.phi_J, N);
    const double scale = std::pow(L, -t.alpha);
    const double centre = t.phi_J - t.b * scale, width = t.dx * scale;
    for (int k = 0; k < per_size; ++k) {
      Point p;
      p.phi = centre + width * (-3.0 + 6.0 * k / (per_size - 1));
      p.N = N;
      p.samples = samples;
      p.jammed_fraction = double(noise.binomial(samples, jf_model(t, p.phi, N))) / double(samples);
      p.gamma_dot = 0;
      out.push_back(p);
    }
  }
  return out;
}

struct ScalingTruth {  // paper case A
  double phi_J = 0.8425, beta = 0.43, y_phi = 1.09, y_phi_p = 1.06, S0 = 0.96, P0 = 8.0, A_s = 21,
         A_p = 24, B_s = 11157, B_p = 16803;
};

inline double scaling_model(double phi, double gd, double phi_J, double beta, double y, double V0,
                            double A, double B) {
  const double x = (phi - phi_J) / std::pow(gd, beta);
  const double f = x > 0 ? V0 * (1 + A * std::pow(x, y)) : V0 / (1 + B * std::pow(-x, 2 / beta - y));
  return std::pow(gd, beta * y) * f;
}

// Log-normal noise of relative size rel, reported as V_err = rel * V.
inline std::vector<Point> scaling_points(const ScalingTruth& t, uint64_t seed, double rel = 0.03) {
  Noise noise(seed);
  std::vector<Point> out;
  for (double gd : {5e-7, 1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5}) {
    for (double phi : {0.826, 0.832, 0.837, 0.840, 0.845, 0.848, 0.853, 0.86}) {
      Point p;
      p.phi = phi, p.gamma_dot = gd, p.mu = 0, p.N = 4000;
      p.S = scaling_model(phi, gd, t.phi_J, t.beta, t.y_phi, t.S0, t.A_s, t.B_s) * std::exp(rel * noise.normal());
      p.P = scaling_model(phi, gd, t.phi_J, t.beta, t.y_phi_p, t.P0, t.A_p, t.B_p) * std::exp(rel * noise.normal());
      p.S_err = rel * p.S, p.P_err = rel * p.P;
      p.jammed_fraction = NAN;
      out.push_back(p);
    }
  }
  return out;
}

// A scaling data set with the features of real runs, each switchable: corrections to scaling
// V (1 + c (gdot / gdot_max)^omega), S and P noise correlated with rho (and S_P_cov reported),
// and error bars that are themselves estimates with relative scatter err_scatter.
struct ScalingDesign {
  std::vector<double> rates = {5e-7, 1e-6, 2e-6, 5e-6, 1e-5, 2e-5, 5e-5};
  std::vector<double> phis = {0.826, 0.832, 0.837, 0.840, 0.845, 0.848, 0.853, 0.86};
  long long N = 4000;
  double rel = 0.03;
  double rho = 0;
  bool report_cov = false;
  double err_scatter = 0;
  double c_S = 0, c_P = 0, omega = 1;
};

// The demo campaign's SLLOD design (campaigns/demo.json): 7 phi, 3 rates within one decade,
// N = 256; 5% errors (assumed: one seed of strain 1 at N = 256).
inline ScalingDesign demo_design() {
  ScalingDesign d;
  d.rates = {1e-4, 3e-4, 1e-3};
  d.phis = {0.80, 0.82, 0.83, 0.84, 0.85, 0.86, 0.88};
  d.N = 256;
  d.rel = 0.05;
  return d;
}

inline std::vector<Point> scaling_points(const ScalingTruth& t, const ScalingDesign& d,
                                         uint64_t seed) {
  Noise noise(seed);
  std::vector<Point> out;
  const double top = d.rates.back();
  for (double gd : d.rates) {
    const double corr_S = 1 + d.c_S * std::pow(gd / top, d.omega);
    const double corr_P = 1 + d.c_P * std::pow(gd / top, d.omega);
    for (double phi : d.phis) {
      Point p;
      p.phi = phi, p.gamma_dot = gd, p.mu = 0, p.N = d.N;
      const double z1 = noise.normal(), z2 = noise.normal();
      const double zS = z1, zP = d.rho * z1 + std::sqrt(1 - d.rho * d.rho) * z2;
      p.S = corr_S * scaling_model(phi, gd, t.phi_J, t.beta, t.y_phi, t.S0, t.A_s, t.B_s) *
            std::exp(d.rel * zS);
      p.P = corr_P * scaling_model(phi, gd, t.phi_J, t.beta, t.y_phi_p, t.P0, t.A_p, t.B_p) *
            std::exp(d.rel * zP);
      const double fS = std::max(0.2, 1 + d.err_scatter * noise.normal());
      const double fP = std::max(0.2, 1 + d.err_scatter * noise.normal());
      p.S_err = d.rel * fS * p.S, p.P_err = d.rel * fP * p.P;
      p.S_P_cov = d.report_cov ? d.rho * d.rel * d.rel * p.S * p.P : NAN;
      if (d.report_cov && std::fabs(p.S_P_cov) > p.S_err * p.P_err) {
        p.S_P_cov = std::copysign(p.S_err * p.P_err, p.S_P_cov);
      }
      p.jammed_fraction = NAN;
      out.push_back(p);
    }
  }
  return out;
}

struct FrictionalTruth {
  std::vector<double> mu = {0.2, 0.4, 0.8, 2.0}, phi_S = {0.82, 0.81, 0.79, 0.78},
                      A = {0.10, 0.11, 0.12, 0.12};
  double B = 0.44, y_phi = 0.97, y_phi_p = 0.98;
};

inline std::vector<Point> frictional_points(const FrictionalTruth& t, uint64_t seed, double rel = 0.02) {
  Noise noise(seed);
  std::vector<Point> out;
  for (size_t m = 0; m < t.mu.size(); ++m) {
    for (double d : {0.004, 0.008, 0.015, 0.025, 0.04, 0.06}) {
      Point p;
      p.phi = t.phi_S[m] + d, p.gamma_dot = 5e-6, p.mu = t.mu[m], p.N = 4000;
      p.S = t.A[m] * std::pow(d, t.y_phi) * std::exp(rel * noise.normal());
      p.P = t.B * std::pow(d, t.y_phi_p) * std::exp(rel * noise.normal());
      p.S_err = rel * p.S, p.P_err = rel * p.P;
      p.jammed_fraction = NAN;
      out.push_back(p);
    }
  }
  return out;
}

inline const ParamValue& param(const FitResult& r, const std::string& name) {
  for (const auto& [n, v] : r.params) {
    if (n == name) return v;
  }
  static const ParamValue missing{NAN, NAN, NAN, false, false, std::nullopt};
  return missing;
}

// Counts, per parameter, how often |fit - truth| < k stderr over repeated fits.
struct Coverage {
  std::map<std::string, int> within, total;
  void add(const FitResult& r, const std::string& name, double truth, double k = 1.0) {
    const ParamValue& v = param(r, name);
    total[name] += 1;
    within[name] += std::fabs(v.value - truth) < k * v.stderr_;
  }
  double fraction(const std::string& name) const {
    return double(within.at(name)) / double(total.at(name));
  }
};

}  // namespace sj::fit::testing
