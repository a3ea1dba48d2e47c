// Pure single-pair contact kernels (spec/model.md "Contact forces"): scalars in, scalars out.
#pragma once
#include <cmath>

namespace sj::dem {

// Normal force magnitude along n_ij on disk i: h_n = k_n delta - eta_n v_n, cut at zero so the
// dashpot never attracts (the contact's force ends when h_n reaches 0, before delta does).
// v_n = v_ij . n_ij < 0 while approaching.
inline double normal_force(double delta, double v_n, double k_n, double eta_n) {
  const double h_n = k_n * delta - eta_n * v_n;
  return h_n > 0.0 ? h_n : 0.0;
}

// Tangential force on disk i along t_ij and the history after this step (docs/friction.md
// "Stick rule"). The trial force uses the history advanced to the force's own time as if the
// contact stuck, u_t + du (du: the slip over the step, the trapezoid dt (v_t,prev + v_t)/2 in a
// time step, 0 for an evaluation that does not advance time). Using u_t of the previous step
// instead would lag the spring by one step (in effect eta_t - k_t dt) and make the scheme first
// order. The history then takes the increment only while sticking (|h_t| < mu f_n) or moving
// back (u_t v_t < 0), and is frozen while sliding: the paper's rule, not LAMMPS's rescaling of
// the spring to the cap.
struct TangentialResult {
  double f_t;     // scalar along t_ij, force on i
  double u_next;  // history after this step
};

inline TangentialResult tangential_force(double u_t, double du, double v_t, double f_n, double k_t,
                                         double eta_t, double mu) {
  const double u_trial = u_t + du;
  const double h_t = -k_t * u_trial - eta_t * v_t;
  const double cap = mu * f_n;  // f_n >= 0 already
  const bool stick = std::abs(h_t) < cap;
  const double f_t = stick ? h_t : std::copysign(cap, h_t);
  const bool advance = stick || u_t * v_t < 0.0;
  return {f_t, advance ? u_trial : u_t};
}

}  // namespace sj::dem
