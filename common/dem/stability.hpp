// The largest time step the integrators accept for given contact constants (docs/engine.md
// "Time step"). Pure function; the job validator and the engine both use it.
#pragma once
#include <algorithm>
#include <cmath>

#include "common/dem/contact_params.hpp"

namespace sj::dem {

// Velocity Verlet is stable for omega*dt < 2. The stiffest mode of a disk (m = 1, the smallest
// disk has the same mass) caged by up to z_max = 8 contacts has omega^2 <= 2 z_max k / m, so
// dt < 2 / sqrt(16 k) = 0.5 / sqrt(k). The explicit dashpot adds a damping rate of up to
// 2 z_max eta / m; the scheme stays stable while that rate times dt stays below 2, i.e.
// dt < 1 / (8 eta). The same bounds apply to k_t, eta_t when mu > 0 (the rotational mode of a
// disk with I = m sigma^2/8 has the same frequency scale). A factor 0.8 keeps a margin.
inline double dt_stability_limit(const ContactParams& p) {
  double k = p.k_n, eta = p.eta_n;
  if (p.mu > 0) {
    k = std::max(k, p.k_t);
    eta = std::max(eta, p.eta_t);
  }
  double limit = 0.8 * 0.5 / std::sqrt(k);
  if (eta > 0) limit = std::min(limit, 0.8 / (8.0 * eta));
  return limit;
}

}  // namespace sj::dem
