// One force evaluation for validation (`shearjam-worker forces`): the same kernels as the run.
#include "common/dem/evaluate_forces.hpp"

#include <cmath>
#include <string>

#include "common/dem/dynamics.hpp"

namespace sj::dem {

Result<ForceReport> evaluate_forces(const SystemState& state, const ContactParams& params,
                                    double gamma_dot, double dt_for_history) {
  const size_t n = state.size();
  if (n < 2) return Error{"config", "needs at least 2 disks"};
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(state.x[i]) || !std::isfinite(state.y[i]) || !std::isfinite(state.px[i]) ||
        !std::isfinite(state.py[i]) || !(state.diameter[i] > 0))
      return Error{"config", "disk " + std::to_string(i) + " has a non-finite value or a diameter <= 0"};
  }
  if (params.mu > 0) return Error{"mu", "frictional forces are not available in this engine build yet"};
  Dynamics d;
  if (auto st = load_dynamics(d, state, params, gamma_dot, 0.0, 1, 0.0); !st.ok()) return st.error();
  StepSample sample;
  refresh_forces(d, &sample);
  ForceReport rep;
  rep.fx.assign(n, 0.0);
  rep.fy.assign(n, 0.0);
  rep.torque.assign(n, 0.0);
  for (size_t k = 0; k < n; ++k) {
    rep.fx[d.id[k]] = d.f.fx[k];
    rep.fy[d.id[k]] = d.f.fy[k];
  }
  const double area = state.L * state.L;
  rep.sxx = sample.contacts.sxx / area;
  rep.sxy = sample.contacts.sxy / area;
  rep.syx = sample.contacts.syx / area;
  rep.syy = sample.contacts.syy / area;
  rep.S = -rep.sxy;
  rep.P = 0.5 * (rep.sxx + rep.syy);
  rep.z = 2.0 * double(sample.contacts.contacts) / double(n);
  rep.contacts_after = state.contacts;
  return rep;
}

}  // namespace sj::dem
