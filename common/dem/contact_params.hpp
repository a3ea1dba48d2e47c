// Contact-law constants (spec/model.md "Contact forces"); defaults are the paper's.
#pragma once

namespace sj::dem {

struct ContactParams {
  double k_n = 1.0;    // normal spring constant
  double eta_n = 1.0;  // normal dashpot
  double k_t = 1.0;    // tangential spring constant (used only when mu > 0)
  double eta_t = 1.0;  // tangential dashpot (used only when mu > 0)
  double mu = 0.0;     // Coulomb friction coefficient; 0 selects the frictionless code path
};

}  // namespace sj::dem
