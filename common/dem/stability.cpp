// Linear stability of the damped velocity-Verlet scheme (stability.hpp).
#include "common/dem/stability.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace sj::dem {

double scheme_spectral_radius(double lam_k, double lam_d, double dt) {
  // State (x, p, a) with a = -lam_k x - lam_d v_pred; one step of integrator.cpp applied to each
  // unit vector gives the columns of the map.
  Eigen::Matrix3d m;
  for (int c = 0; c < 3; ++c) {
    const double x = c == 0, p = c == 1, a = c == 2;
    const double p_half = p + 0.5 * dt * a, v_pred = p + dt * a;
    const double x_new = x + dt * p_half;
    const double a_new = -lam_k * x_new - lam_d * v_pred;
    m.col(c) << x_new, p_half + 0.5 * dt * a_new, a_new;
  }
  return m.eigenvalues().cwiseAbs().maxCoeff();
}

double scheme_dt_critical(double lam_k, double lam_d) {
  // Undamped Verlet is stable for dt < 2/sqrt(lam_k), the predicted dashpot alone for
  // lam_d dt < 2; the critical dt lies below both. The radius crosses 1 once on that interval.
  double hi = 2.0 / std::sqrt(std::max(lam_k, 1e-300));
  if (lam_d > 0) hi = std::min(hi, 2.0 / lam_d);
  double lo = 0.0;
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (scheme_spectral_radius(lam_k, lam_d, mid) <= 1.0 + 1e-12 ? lo : hi) = mid;
  }
  return lo;
}

double dt_stability_limit(const ContactParams& p) {
  return kStabilitySafety * scheme_dt_critical(spring_eigen_bound(p), dashpot_eigen_bound(p));
}

}  // namespace sj::dem
