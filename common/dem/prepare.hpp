// Preparation protocol of a seeded start (docs/engine.md "Preparation"): random centres, then
// FIRE minimisation of the elastic energy at fixed phi, then zero momenta.
#pragma once
#include <cstdint>

#include "common/dem/contact_params.hpp"
#include "common/dem/dynamics.hpp"
#include "common/dem/run.hpp"
#include "common/dem/state.hpp"
#include "common/util/result.hpp"

namespace sj::dem {

struct FireOptions {
  double force_tol = 1e-9;   // stop when every disk's force is below this (k_n sigma_0 units)
  int64_t max_iterations = 4000;  // enough to resolve random overlaps; the transient does the rest
  double dt_start = 0.05, dt_max = 0.2;
  int delay = 5;             // N_min: steps of downhill motion before dt may grow
  double f_inc = 1.1, f_dec = 0.5, alpha_start = 0.1, f_alpha = 0.99;
};

struct FireReport {
  int64_t iterations = 0;
  double max_force = 0;
  bool converged = false;
};

// FIRE's running state between steps.
struct FireMixState {
  double alpha = 0.1;
  int downhill = 0;  // consecutive steps with positive power
};

// One FIRE velocity update after an MD step, on translation and (frictional path) spins: mixes
// the velocities towards the force while the power F.v is positive (growing dt up to
// options.dt_max after `delay` such steps), otherwise halves dt and stops every disk. Returns false
// in that second case. Serial sums: fixed order, deterministic.
bool fire_mix(Dynamics& d, FireMixState& state, const FireOptions& options);

// FIRE (Bitzek et al., PRL 97, 170201 (2006)) on the elastic energy of `d` (its dashpots are
// switched off for the minimisation and restored after). Leaves momenta zero and forces fresh.
// dt grows at most to options.dt_max and to the stability limit of the elastic constants. An
// integration that runs away is an error, never a silently unconverged start.
Result<FireReport> fire_minimize(Dynamics& d, const FireOptions& options);

// The seeded start of a job: random_configuration + fire_minimize (elastic, eta = 0), with how
// far FIRE got (recorded in /config).
struct PreparedStart {
  SystemState state;
  PreparationReport report;
};
Result<PreparedStart> prepared_configuration(int64_t N, double phi, uint64_t seed,
                                             const ContactParams& params, int threads);

}  // namespace sj::dem
