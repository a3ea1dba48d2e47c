// The stress formulas of spec/model.md "Stress", in one place: virial S and P from the contact
// sums, kinetic parts from the momenta, and the mean contact number. Every driver, the block
// accumulator and the `forces` command read their stresses through here.
#pragma once
#include <cstdint>

#include "common/dem/forces.hpp"
#include "common/dem/observables.hpp"

namespace sj::dem {

struct StressSample {
  double S = 0, P = 0;          // virial: S = -sum x_ij f_ij,y / L^2, P = sum r_ij.f_ij / (2 L^2)
  double S_kin = 0, P_kin = 0;  // -sum p_x p_y / L^2, sum |p|^2 / (2 L^2)
  double kinetic_energy = 0;    // peculiar translational plus rotational, total
  double z = 0;                 // 2 * contacts / N
};

inline double shear_stress(const ContactSums& c, double area) { return -c.sxy / area; }
inline double pressure(const ContactSums& c, double area) { return 0.5 * (c.sxx + c.syy) / area; }

inline StressSample stress_of(const ContactSums& c, const KineticSums& k, double area, int64_t n) {
  StressSample s;
  s.S = shear_stress(c, area);
  s.P = pressure(c, area);
  s.S_kin = -k.pxpy / area;
  s.P_kin = 0.5 * k.p2 / area;
  s.kinetic_energy = 0.5 * (k.p2 + k.iw2);
  s.z = 2.0 * double(c.contacts) / double(n);
  return s;
}

}  // namespace sj::dem
