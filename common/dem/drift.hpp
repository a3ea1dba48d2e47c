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

// Everything the first half of a step reads and writes, at the strain the step goes to: the
// translational arrays, and on the frictional path (omega non-null) the spin arrays.
struct FirstHalf {
  DriftArrays a;
  double* omega = nullptr;
  double* d_omega_pred = nullptr;
  double* torque = nullptr;
  const double* inv_inertia = nullptr;
  const double* diameter = nullptr;
  LeesEdwardsBox box;
  double dt = 0;
  double gamma_dot = 0;
};

// The largest |p|^2 and (frictional path) rim speed^2 that a first half left.
struct DriftPeaks {
  double v2 = 0;
  double rim2 = 0;
  void join(const DriftPeaks& o) {
    v2 = v2 > o.v2 ? v2 : o.v2;
    rim2 = rim2 > o.rim2 ? rim2 : o.rim2;
  }
};

// Both halves of the drift (drift_range, spin_drift_range) over disks [begin, end), into peaks.
// Disk by disk, so any split of the disks into ranges gives the same bits and the same peaks.
void first_half_range(const FirstHalf& h, int64_t begin, int64_t end, DriftPeaks& peaks);

}  // namespace sj::dem
