// Kinetic parts of stress and pressure and the kinetic energy (spec/model.md "Stress").
#pragma once
#include <cstdint>

namespace sj::dem {

struct KineticSums {
  double pxpy = 0;  // sum p_x p_y
  double p2 = 0;    // sum |p|^2
};

// Chunked in fixed blocks of particles so the sum's order is independent of the thread count.
KineticSums kinetic_sums(const double* px, const double* py, int64_t n, int threads);

}  // namespace sj::dem
