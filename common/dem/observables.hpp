// Kinetic parts of stress and pressure and the kinetic energy (spec/model.md "Stress").
#pragma once
#include <cstdint>

namespace sj::dem {

struct KineticSums {
  double pxpy = 0;  // sum p_x p_y
  double p2 = 0;    // sum |p|^2
  double iw2 = 0;   // sum I omega^2 (frictional path; 0 otherwise)
};

// Chunked in fixed blocks of particles so the sum's order is independent of the thread count.
KineticSums kinetic_sums(const double* px, const double* py, int64_t n, int threads);

// sum I_i omega_i^2 with I = m sigma^2 / 8 (m = 1), in the same fixed chunks.
double rotational_sum(const double* omega, const double* diameter, int64_t n, int threads);

}  // namespace sj::dem
