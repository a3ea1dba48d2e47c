// One force evaluation of a configuration, no time step (the `forces` validation command).
#pragma once
#include <vector>

#include "common/dem/contact_params.hpp"
#include "common/dem/state.hpp"
#include "common/util/result.hpp"

namespace sj::dem {

struct ForceReport {
  std::vector<double> fx, fy;  // total contact force on each disk
  std::vector<double> torque;  // counter-clockwise; zero when mu = 0
  // Virial sums per area: s_ab = (1/L^2) sum_{i<j} r_ij,a f_ij,b. Then S = -sxy, P = (sxx+syy)/2.
  double sxx = 0, sxy = 0, syx = 0, syy = 0;
  double S = 0, P = 0;
  double z = 0;  // mean contact number 2 * contacts / N
  // The history as it would be after this step's stick rule (for frictional inputs).
  std::vector<TangentialContact> contacts_after;
};

// Evaluates contact forces of `state` at its own strain (Lees-Edwards offset = strain*L mod L),
// with lab-frame relative velocities built from the peculiar momenta and gamma_dot. Tangential
// history comes from state.contacts and is not advanced in `state`. Errors: box too small for
// the minimum image, non-finite input, mu > 0 without support.
Result<ForceReport> evaluate_forces(const SystemState& state, const ContactParams& params,
                                    double gamma_dot, double dt_for_history = 0.0);

}  // namespace sj::dem
