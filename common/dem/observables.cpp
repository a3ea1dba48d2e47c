// Deterministic chunked reductions for the kinetic observables.
#include "common/dem/observables.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <vector>

#include "common/dem/thread_team.hpp"
#include "common/dem/vector_width.hpp"

namespace sj::dem {
namespace {

constexpr int64_t kChunk = 1024;

// The maxima compare bit patterns: for doubles >= +0.0 the order of their bits as unsigned
// integers is the order of their values, a NaN of either sign lies above +inf, and an integer
// maximum takes one cycle where a floating-point select (with its NaN rule) chains three or four
// operations through the accumulator: the loop then runs at load speed. Found NaN: +inf.
inline double peak_value(uint64_t bits) {
  constexpr uint64_t kInfBits = 0x7ff0000000000000ULL;
  return bits > kInfBits ? HUGE_VAL : std::bit_cast<double>(bits);
}

[[gnu::always_inline]] inline double largest_force2_body(const double* __restrict fx,
                                                         const double* __restrict fy, int64_t n) {
  uint64_t peak = 0;  // +0.0; a sum of squares is never -0.0
#pragma omp simd reduction(max : peak)
  for (int64_t i = 0; i < n; ++i) {
    const uint64_t f2 = std::bit_cast<uint64_t>(fx[i] * fx[i] + fy[i] * fy[i]);
    peak = peak > f2 ? peak : f2;
  }
  return peak_value(peak);
}

[[gnu::always_inline]] inline double largest_abs_body(const double* __restrict v, int64_t n) {
  constexpr uint64_t kMagnitude = 0x7fffffffffffffffULL;  // |v|: the sign bit cleared
  uint64_t peak = 0;
#pragma omp simd reduction(max : peak)
  for (int64_t i = 0; i < n; ++i) {
    const uint64_t a = std::bit_cast<uint64_t>(v[i]) & kMagnitude;
    peak = peak > a ? peak : a;
  }
  return peak_value(peak);
}

SJ_VECTOR_VARIANTS(double, largest_force2, (const double* fx, const double* fy, int64_t n),
                   (fx, fy, n))
SJ_VECTOR_VARIANTS(double, largest_abs, (const double* v, int64_t n), (v, n))

}  // namespace

KineticSums kinetic_sums(const double* px, const double* py, const double* omega,
                         const double* diameter, int64_t n, ThreadTeam* team) {
  const int64_t nchunks = (n + kChunk - 1) / kChunk;
  std::vector<KineticSums> partial(nchunks);
  const int parts = team ? team->size() : 1;
  run_parts(team, parts, [&](int t) {
    for (int64_t c = nchunks * t / parts; c < nchunks * (t + 1) / parts; ++c) {
      KineticSums s;
      const int64_t end = std::min(n, (c + 1) * kChunk);
      for (int64_t i = c * kChunk; i < end; ++i) {
        s.pxpy += px[i] * py[i];
        s.p2 += px[i] * px[i] + py[i] * py[i];
      }
      if (omega) {
        for (int64_t i = c * kChunk; i < end; ++i)
          s.iw2 += 0.125 * diameter[i] * diameter[i] * omega[i] * omega[i];
      }
      partial[c] = s;
    }
  });
  KineticSums total;
  for (const KineticSums& s : partial) {
    total.pxpy += s.pxpy;
    total.p2 += s.p2;
    total.iw2 += s.iw2;
  }
  return total;
}

ForcePeaks force_peaks(const double* fx, const double* fy, const double* torque, int64_t n) {
  ForcePeaks p;
  p.f2 = largest_force2(fx, fy, n);
  if (torque) p.torque = largest_abs(torque, n);
  return p;
}

}  // namespace sj::dem
