// Element-wise first half of the time step (drift.hpp). The expressions are the integrator's of
// engine version 0.2.0, operation for operation, so the vector and scalar forms give the same bits.
#include "common/dem/drift.hpp"

#include <algorithm>
#include <cmath>

#include "common/dem/vector_width.hpp"

namespace sj::dem {
namespace {

struct DriftResult {
  double vmax2;
  int64_t outside;  // disks that left [0, L)^2 (or became non-finite)
};

[[gnu::always_inline]] inline DriftResult drift_kernel_body(const DriftArrays& a, int64_t begin,
                                                            int64_t end, double dt, double g,
                                                            double L) {
  double* __restrict x = a.x;
  double* __restrict y = a.y;
  double* __restrict px = a.px;
  double* __restrict py = a.py;
  double* __restrict fx = a.fx;
  double* __restrict fy = a.fy;
  double* __restrict vxp = a.vx_pred;
  double* __restrict vyp = a.vy_pred;
  const double half_dt = 0.5 * dt;
  double vmax2 = 0;
  int64_t outside = 0;
#pragma omp simd reduction(max : vmax2) reduction(+ : outside)
  for (int64_t i = begin; i < end; ++i) {
    const double ax = fx[i] - g * py[i], ay = fy[i];
    fx[i] = 0.0;
    fy[i] = 0.0;
    const double pxh = px[i] + half_dt * ax, pyh = py[i] + half_dt * ay;
    vxp[i] = px[i] + dt * ax;
    vyp[i] = py[i] + dt * ay;
    const double y_old = y[i], y_new = y_old + dt * pyh;
    const double xn = x[i] + dt * (pxh + g * 0.5 * (y_old + y_new));  // streaming at mid height
    x[i] = xn;
    y[i] = y_new;
    px[i] = pxh;
    py[i] = pyh;
    outside += (y_new >= 0 && y_new < L && xn >= 0 && xn < L) ? 0 : 1;
    // A NaN would vanish in a max: count it as infinitely fast, so the runaway check sees it.
    const double v2 = pxh * pxh + pyh * pyh;
    const double v2_or_inf = v2 == v2 ? v2 : HUGE_VAL;
    vmax2 = vmax2 > v2_or_inf ? vmax2 : v2_or_inf;
  }
  return {vmax2, outside};
}

[[gnu::always_inline]] inline double spin_kernel_body(double* __restrict w, double* __restrict wp,
                                                      double* __restrict tq,
                                                      const double* __restrict inv_i,
                                                      const double* __restrict dia, int64_t begin,
                                                      int64_t end, double dt) {
  const double half_dt = 0.5 * dt;
  double max2 = 0;
#pragma omp simd reduction(max : max2)
  for (int64_t i = begin; i < end; ++i) {
    const double alpha = tq[i] * inv_i[i];
    tq[i] = 0.0;
    wp[i] = dia[i] * (w[i] + dt * alpha);
    const double wn = w[i] + half_dt * alpha;
    w[i] = wn;
    const double rim = 0.5 * dia[i] * wn;
    const double rim2 = rim == rim ? rim * rim : HUGE_VAL;
    max2 = max2 > rim2 ? max2 : rim2;
  }
  return max2;
}

SJ_VECTOR_VARIANTS(DriftResult, drift_kernel,
                   (const DriftArrays& a, int64_t begin, int64_t end, double dt, double g,
                    double L),
                   (a, begin, end, dt, g, L))
SJ_VECTOR_VARIANTS(double, spin_kernel,
                   (double* w, double* wp, double* tq, const double* inv_i, const double* dia,
                    int64_t begin, int64_t end, double dt),
                   (w, wp, tq, inv_i, dia, begin, end, dt))

}  // namespace

double drift_range(const DriftArrays& a, int64_t begin, int64_t end, double dt, double gamma_dot,
                   const LeesEdwardsBox& box) {
  // In chunks, so that a disk leaving the box costs a wrap pass over its chunk, not the range: at
  // a million disks a few leave at every step, and a pass over the whole range took 3% of a step.
  constexpr int64_t kWrapChunk = 2048;
  double vmax2 = 0;
  for (int64_t c0 = begin; c0 < end; c0 += kWrapChunk) {
    const int64_t c1 = std::min(end, c0 + kWrapChunk);
    const DriftResult r = drift_kernel(a, c0, c1, dt, gamma_dot, box.L);
    if (r.outside > 0) {
      // wrap leaves a disk inside the box unchanged: wrapping after the store is wrapping before.
      for (int64_t i = c0; i < c1; ++i) box.wrap(a.x[i], a.y[i]);
    }
    vmax2 = vmax2 > r.vmax2 ? vmax2 : r.vmax2;
  }
  return vmax2;
}

double spin_drift_range(double* omega, double* d_omega_pred, double* torque,
                        const double* inv_inertia, const double* diameter, int64_t begin,
                        int64_t end, double dt) {
  return spin_kernel(omega, d_omega_pred, torque, inv_inertia, diameter, begin, end, dt);
}

void first_half_range(const FirstHalf& h, int64_t begin, int64_t end, DriftPeaks& peaks) {
  if (begin >= end) return;
  DriftPeaks here;
  here.v2 = drift_range(h.a, begin, end, h.dt, h.gamma_dot, h.box);
  if (h.omega) {
    here.rim2 = spin_drift_range(h.omega, h.d_omega_pred, h.torque, h.inv_inertia, h.diameter,
                                 begin, end, h.dt);
  }
  peaks.join(here);
}

}  // namespace sj::dem
