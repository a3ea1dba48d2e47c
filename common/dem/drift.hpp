// The first half of a velocity-Verlet SLLOD step over a range of disks (integrator.cpp): half
// kick, predicted velocities for the dashpots, drift with streaming at the midpoint height, and
// the largest speed for the runaway check and the list's displacement bound. Element-wise, so it
// runs in vector registers; the rare disk that left the box is wrapped afterwards.
#pragma once
#include <cstdint>

#include "common/dem/box.hpp"

namespace sj::dem {

// fx and fy are read and then set to +0.0: the drift consumes the forces, so the force loop that
// follows starts from zeroed outputs without a pass of its own (ForceOutput::zeroed).
struct DriftArrays {
  double* x;
  double* y;
  double* px;
  double* py;
  double* fx;
  double* fy;
  double* vx_pred;
  double* vy_pred;
};

// Disks [begin, end). Returns the largest |p|^2 after the half kick (a NaN counts as infinite).
double drift_range(const DriftArrays& a, int64_t begin, int64_t end, double dt, double gamma_dot,
                   const LeesEdwardsBox& box);

// The spin half: d_omega_pred = d (omega + dt alpha), the predicted spin times the diameter (what
// the force loop's slip needs per disk), omega += dt/2 alpha (alpha = tau / I), over [begin, end);
// the torques are consumed (set to +0.0) as fx and fy are. Returns the largest
// (rim speed)^2 = (sigma omega / 2)^2 (a NaN counts as infinite).
double spin_drift_range(double* omega, double* d_omega_pred, double* torque,
                        const double* inv_inertia, const double* diameter, int64_t begin,
                        int64_t end, double dt);

}  // namespace sj::dem
