// Four-species random configurations (spec/model.md "System"); deterministic for a seed.
#include "common/dem/packing.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "common/dem/rng.hpp"

namespace sj::dem {

double box_side(int64_t N, double phi) {
  double sum_sq = 0;
  for (double d : kSpeciesDiameters) sum_sq += d * d;
  const double area = double(N / 4) * sum_sq * std::numbers::pi / 4.0;
  return std::sqrt(area / phi);
}

double packing_fraction(const SystemState& s) {
  double area = 0;
  for (double d : s.diameter) area += std::numbers::pi * d * d / 4.0;
  return area / (s.L * s.L);
}

Result<SystemState> random_configuration(int64_t N, double phi, uint64_t seed) {
  if (N < 4 || N % 4 != 0) return Error{"N", "must be a multiple of 4 and >= 4, got " + std::to_string(N)};
  if (!(phi > 0 && phi < 1)) return Error{"phi", "must be in (0, 1)"};
  SystemState s;
  resize_state(s, size_t(N));
  s.L = box_side(N, phi);
  Rng rng(seed);
  for (int64_t i = 0; i < N; ++i) s.diameter[i] = kSpeciesDiameters[i % 4];
  for (int64_t i = N - 1; i > 0; --i) {  // Fisher-Yates, so species are not interleaved by index
    const int64_t k = int64_t(rng.below(uint64_t(i + 1)));
    std::swap(s.diameter[i], s.diameter[k]);
  }
  for (int64_t i = 0; i < N; ++i) {
    s.x[i] = rng.uniform() * s.L;
    s.y[i] = rng.uniform() * s.L;
  }
  return s;
}

}  // namespace sj::dem
