// The largest time step the integrators accept for given contact constants (docs/engine.md
// "Time step"). Pure functions; the job validator, FIRE and the engine all use them.
#pragma once

#include "common/dem/contact_params.hpp"

namespace sj::dem {

// Spectral radius of the scheme's one-step map for one normal mode of the linearised contact
// network: x'' = -lam_k x - lam_d x' (mass-weighted eigenvalues of the spring and dashpot
// matrices), integrated as integrator.cpp does (velocity Verlet, dashpot velocity predicted as
// p + dt a). The scheme is stable for a mode while this is <= 1.
double scheme_spectral_radius(double lam_k, double lam_d, double dt);

// The largest dt for which the mode (lam_k, lam_d) is stable (bisection on the radius).
double scheme_dt_critical(double lam_k, double lam_d);

// Bounds on the largest eigenvalues: each contact contributes k |g|^2 along its gradient g in
// mass-weighted coordinates, |g|^2 = 2/m for the normal spring and 2/m + 2 * 2/m for a sticking
// tangential spring (translation of both disks plus their spins, I = m sigma^2 / 8 giving the
// contact point an inverse mass of 2/m each), so lam <= z_eff (2 k_n + 6 k_t) (likewise for the
// dashpots) with z_eff a contact number. z_eff = 8 is the Gershgorin bound for eight contacts per
// disk, far from what packings reach: bench/stability measured the largest eigenvalues of prepared
// packings at phi = 0.84 to 0.98 (N = 256 and 1024, frictionless and with every contact sticking)
// and found z_eff <= 2.95, saturating with phi; kStabilityZeff adds a 19% margin.
inline constexpr double kStabilityZeff = 3.5;
// Fraction of the critical dt the validator accepts.
inline constexpr double kStabilitySafety = 0.8;

inline double spring_eigen_bound(const ContactParams& p) {
  return kStabilityZeff * (2.0 * p.k_n + (p.mu > 0 ? 6.0 * p.k_t : 0.0));
}
inline double dashpot_eigen_bound(const ContactParams& p) {
  return kStabilityZeff * (2.0 * p.eta_n + (p.mu > 0 ? 6.0 * p.eta_t : 0.0));
}

// Speeds and energies of a contact network scale with its stiffness (a speed as sqrt(k/m) delta,
// an energy as k delta^2): the runaway thresholds, written for k = 1, are multiplied by these.
inline double stiffest_spring(const ContactParams& p) {
  double k = p.k_n > 1.0 ? p.k_n : 1.0;
  if (p.mu > 0 && p.k_t > k) k = p.k_t;
  return k;
}

// The validator's limit: kStabilitySafety times the critical dt of the stiffest bounded mode.
double dt_stability_limit(const ContactParams& p);

}  // namespace sj::dem
