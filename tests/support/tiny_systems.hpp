// Hand-built small systems and an independent brute-force force/stress reference for tests.
#pragma once
#include <cmath>
#include <vector>

#include "common/dem/contact_params.hpp"
#include "common/dem/rng.hpp"
#include "common/dem/state.hpp"

namespace sj::test {

inline dem::SystemState make_state(double L, const std::vector<double>& x, const std::vector<double>& y,
                                   const std::vector<double>& d) {
  dem::SystemState s;
  dem::resize_state(s, x.size());
  s.L = L;
  s.x = x;
  s.y = y;
  s.diameter = d;
  return s;
}

// Random positions and peculiar momenta (overlaps allowed) at packing fraction ~phi.
inline dem::SystemState random_state(int n, double phi, uint64_t seed, double strain, double p_scale) {
  dem::Rng rng(seed);
  std::vector<double> x(n), y(n), d(n);
  double area = 0;
  for (int i = 0; i < n; ++i) {
    d[i] = 0.7 + 0.1 * double(i % 4);
    area += M_PI * d[i] * d[i] / 4;
  }
  const double L = std::sqrt(area / phi);
  for (int i = 0; i < n; ++i) {
    x[i] = rng.uniform() * L;
    y[i] = rng.uniform() * L;
  }
  auto s = make_state(L, x, y, d);
  for (int i = 0; i < n; ++i) {
    s.px[i] = p_scale * (rng.uniform() - 0.5);
    s.py[i] = p_scale * (rng.uniform() - 0.5);
  }
  s.strain = strain;
  return s;
}

struct BruteForces {
  std::vector<double> fx, fy;
  double sxx = 0, sxy = 0, syx = 0, syy = 0;  // per area
  int contacts = 0;
  double potential = 0;  // sum over contacts of k_n delta^2 / 2
};

// O(N^2) over explicit Lees-Edwards images (rows ny = -1, 0, 1 shifted by ny*offset, columns
// nx = -2..2): written without the engine's minimum_image, so it checks it.
inline BruteForces brute_force(const dem::SystemState& s, const dem::ContactParams& p, double gamma_dot) {
  const int n = int(s.size());
  const double L = s.L;
  const double offset = (s.strain - std::floor(s.strain)) * L;
  BruteForces out;
  out.fx.assign(n, 0);
  out.fy.assign(n, 0);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      for (int ny = -1; ny <= 1; ++ny) {
        for (int nx = -2; nx <= 2; ++nx) {
          const double xj = s.x[j] + nx * L + ny * offset, yj = s.y[j] + ny * L;
          const double dx = s.x[i] - xj, dy = s.y[i] - yj;
          const double r = std::sqrt(dx * dx + dy * dy);
          const double sij = 0.5 * (s.diameter[i] + s.diameter[j]);
          if (r >= sij) continue;
          const double nxv = dx / r, nyv = dy / r;
          // lab velocities: p + gamma_dot * y e_x, the image's y being yj
          const double vx = (s.px[i] + gamma_dot * s.y[i]) - (s.px[j] + gamma_dot * yj);
          const double vy = s.py[i] - s.py[j];
          const double h = p.k_n * (sij - r) - p.eta_n * (vx * nxv + vy * nyv);
          const double f = h > 0 ? h : 0;
          out.fx[i] += f * nxv;
          out.fy[i] += f * nyv;
          out.fx[j] -= f * nxv;
          out.fy[j] -= f * nyv;
          out.sxx += dx * f * nxv / (L * L);
          out.sxy += dx * f * nyv / (L * L);
          out.syx += dy * f * nxv / (L * L);
          out.syy += dy * f * nyv / (L * L);
          out.contacts++;
          out.potential += 0.5 * p.k_n * (sij - r) * (sij - r);
        }
      }
    }
  }
  return out;
}

}  // namespace sj::test
