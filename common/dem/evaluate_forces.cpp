// One force evaluation for validation (`shearjam-worker forces`): the same kernels as the run.
#include "common/dem/evaluate_forces.hpp"

#include <cmath>
#include <string>

#include "common/dem/contact_history.hpp"
#include "common/dem/dynamics.hpp"

namespace sj::dem {

Result<ForceReport> evaluate_forces(const SystemState& state, const ContactParams& params,
                                    double gamma_dot, double dt_for_history) {
  const size_t n = state.size();
  if (n < 2) return Error{"config", "needs at least 2 disks"};
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(state.x[i]) || !std::isfinite(state.y[i]) || !std::isfinite(state.px[i]) ||
        !std::isfinite(state.py[i]) || !(state.diameter[i] > 0))
      return Error{"config",
                   "disk " + std::to_string(i) + " has a non-finite value or a diameter <= 0"};
  }
  if (!(params.mu >= 0) || !std::isfinite(params.mu)) return Error{"mu", "must be finite and >= 0"};
  if (state.omega.size() != n) return Error{"omega", "must have one value per disk"};
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(state.omega[i]))
      return Error{"omega", "disk " + std::to_string(i) + " is not finite"};
  }
  for (const auto& c : state.contacts) {
    if (c.i < 0 || c.j <= c.i || c.j >= int64_t(n) || !std::isfinite(c.u_t))
      return Error{"contact_pair", "pair (" + std::to_string(c.i) + ", " + std::to_string(c.j) +
                                       ") must have 0 <= i < j < N and a finite u_t"};
  }
  if (!(dt_for_history >= 0) || !std::isfinite(dt_for_history))
    return Error{"dt", "the history step must be finite and >= 0"};
  Dynamics d;
  // The skin only sets which pairs are listed; 0 lists exactly the contacts.
  if (auto st = load_dynamics(d, state, params, gamma_dot, dt_for_history, 1, 0.0); !st.ok())
    return st.error();
  StepSample sample;
  refresh_forces(d, &sample);
  ForceReport rep;
  rep.fx.assign(n, 0.0);
  rep.fy.assign(n, 0.0);
  rep.torque.assign(n, 0.0);
  for (size_t k = 0; k < n; ++k) {
    rep.fx[d.id[k]] = d.f.fx[k];
    rep.fy[d.id[k]] = d.f.fy[k];
    if (d.frictional) rep.torque[d.id[k]] = d.f.torque[k];
  }
  const double area = state.L * state.L;
  rep.sxx = sample.contacts.sxx / area;
  rep.sxy = sample.contacts.sxy / area;
  rep.syx = sample.contacts.syx / area;
  rep.syy = sample.contacts.syy / area;
  rep.S = -rep.sxy;
  rep.P = 0.5 * (rep.sxx + rep.syy);
  rep.z = 2.0 * double(sample.contacts.contacts) / double(n);
  // The history after one step of dt_for_history at these velocities: refresh_forces left the
  // slip velocities as the step's reference, so the trapezoid's increment is dt * v_t.
  if (d.frictional) {
    compute_forces(d, nullptr, false);
    rep.contacts_after = export_contacts(near_to_outer(d.list, d.ut_next), d.id, d.list);
  }
  return rep;
}

}  // namespace sj::dem
