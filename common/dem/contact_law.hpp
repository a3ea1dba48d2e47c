// Pure single-pair contact kernels (spec/model.md "Contact forces"): scalars in, scalars out.
#pragma once

namespace sj::dem {

// Normal force magnitude along n_ij on disk i: h_n = k_n delta - eta_n v_n, cut at zero so the
// dashpot never attracts (the contact's force ends when h_n reaches 0, before delta does).
// v_n = v_ij . n_ij < 0 while approaching.
inline double normal_force(double delta, double v_n, double k_n, double eta_n) {
  const double h_n = k_n * delta - eta_n * v_n;
  return h_n > 0.0 ? h_n : 0.0;
}

}  // namespace sj::dem
