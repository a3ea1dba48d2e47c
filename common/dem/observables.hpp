// Kinetic parts of stress and pressure and the kinetic energy (spec/model.md "Stress").
#pragma once
#include <cstdint>

namespace sj::dem {

class ThreadTeam;

struct KineticSums {
  double pxpy = 0;  // sum p_x p_y
  double p2 = 0;    // sum |p|^2
  double iw2 = 0;   // sum I omega^2 (frictional path; 0 otherwise)
};

// Chunked in fixed blocks of particles so the sum's order is independent of the thread count;
// the chunks are shared out over the team's threads (team may be null: one thread). iw2 =
// sum I_i omega_i^2 with I = m sigma^2 / 8 (m = 1) when omega and diameter are given.
KineticSums kinetic_sums(const double* px, const double* py, const double* omega,
                         const double* diameter, int64_t n, ThreadTeam* team);

// Largest |F_i|^2 over disks [0, n), and largest |tau_i| where torque is given (else 0). A NaN
// counts as infinite, so a broken force is never taken for balance. A maximum does not depend on
// the order it is taken in: the loop runs in vector registers and gives the serial loop's value.
struct ForcePeaks {
  double f2 = 0;
  double torque = 0;
};
ForcePeaks force_peaks(const double* fx, const double* fy, const double* torque, int64_t n);

}  // namespace sj::dem
