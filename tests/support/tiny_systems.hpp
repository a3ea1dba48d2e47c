// Hand-built small systems and an independent brute-force force/stress reference for tests.
#pragma once
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "common/dem/box.hpp"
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

// random_state with random spins and a random history on about two thirds of the touching pairs
// (any image).
inline dem::SystemState frictional_state(int n, double phi, uint64_t seed, double strain) {
  dem::SystemState s = random_state(n, phi, seed, strain, 0.2);
  dem::Rng rng(seed + 100);
  for (int i = 0; i < n; ++i) s.omega[i] = 0.4 * (rng.uniform() - 0.5);
  dem::LeesEdwardsBox box(s.L, s.strain);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
      box.minimum_image(dx, dy);
      const double sij = 0.5 * (s.diameter[i] + s.diameter[j]);
      if (dx * dx + dy * dy < sij * sij && rng.uniform() < 0.67)
        s.contacts.push_back({i, j, 0.2 * (rng.uniform() - 0.5)});
    }
  return s;
}

struct BruteForces {
  std::vector<double> fx, fy;
  std::vector<double> torque;
  double sxx = 0, sxy = 0, syx = 0, syy = 0;  // per area
  int contacts = 0;
  double potential = 0;  // sum over contacts of k_n delta^2 / 2
};

// With p.mu > 0 the tangential force and torques use s.omega and the history s.contacts (not
// advanced). O(N^2) over explicit Lees-Edwards images (rows ny = -1, 0, 1 shifted by ny*offset, columns
// nx = -2..2): written without the engine's minimum_image, so it checks it.
inline BruteForces brute_force(const dem::SystemState& s, const dem::ContactParams& p, double gamma_dot) {
  const int n = int(s.size());
  const double L = s.L;
  const double offset = (s.strain - std::floor(s.strain)) * L;
  BruteForces out;
  out.fx.assign(n, 0);
  out.fy.assign(n, 0);
  out.torque.assign(n, 0);
  std::map<std::pair<int64_t, int64_t>, double> history;
  for (const auto& c : s.contacts) history[{c.i, c.j}] = c.u_t;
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
          // Tangential part written from the contact-point velocities: point of i at
          // r_i - (sigma_i/2) n moves with v_i + omega_i z x (-(sigma_i/2) n), likewise for j.
          double ftx = 0, fty = 0;
          if (p.mu > 0) {
            const double ci_x = (s.px[i] + gamma_dot * s.y[i]) + s.omega[i] * (0.5 * s.diameter[i] * nyv);
            const double ci_y = s.py[i] - s.omega[i] * (0.5 * s.diameter[i] * nxv);
            const double cj_x = (s.px[j] + gamma_dot * yj) - s.omega[j] * (0.5 * s.diameter[j] * nyv);
            const double cj_y = s.py[j] + s.omega[j] * (0.5 * s.diameter[j] * nxv);
            const double tx = -nyv, ty = nxv;
            const double vt = (ci_x - cj_x) * tx + (ci_y - cj_y) * ty;
            const auto it = history.find({i, j});
            const double u = it == history.end() ? 0.0 : it->second;
            const double trial = -p.k_t * u - p.eta_t * vt;
            const double cap = p.mu * f;
            const double ft = std::abs(trial) < cap ? trial : (trial < 0 ? -cap : cap);
            ftx = ft * tx;
            fty = ft * ty;
            // Torque (r_contact - r_i) x F on i and (r_contact - r_j) x (-F) on j.
            out.torque[i] += (-0.5 * s.diameter[i]) * (nxv * fty - nyv * ftx);
            out.torque[j] += (0.5 * s.diameter[j]) * (nxv * (-fty) - nyv * (-ftx));
          }
          const double fxt = f * nxv + ftx, fyt = f * nyv + fty;
          out.fx[i] += fxt;
          out.fy[i] += fyt;
          out.fx[j] -= fxt;
          out.fy[j] -= fyt;
          out.sxx += dx * fxt / (L * L);
          out.sxy += dx * fyt / (L * L);
          out.syx += dy * fxt / (L * L);
          out.syy += dy * fyt / (L * L);
          out.contacts++;
          out.potential += 0.5 * p.k_n * (sij - r) * (sij - r);
        }
      }
    }
  }
  return out;
}

// Mechanical energy of a state: translational and rotational kinetic energy (I = m sigma^2 / 8)
// plus the normal (brute-force sum) and tangential (k_t u_t^2 / 2) spring energies.
inline double mechanical_energy(const dem::SystemState& s, const dem::ContactParams& p) {
  double e = brute_force(s, p, 0.0).potential;
  for (size_t i = 0; i < s.size(); ++i) {
    e += 0.5 * (s.px[i] * s.px[i] + s.py[i] * s.py[i]);
    e += 0.5 * (s.diameter[i] * s.diameter[i] / 8.0) * s.omega[i] * s.omega[i];
  }
  for (const auto& c : s.contacts) e += 0.5 * p.k_t * c.u_t * c.u_t;
  return e;
}

}  // namespace sj::test
