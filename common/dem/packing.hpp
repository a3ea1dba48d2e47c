// The four-species mixture and the box of spec/model.md "System", and the seeded random start.
#pragma once
#include <cstdint>

#include "common/dem/state.hpp"
#include "common/util/result.hpp"

namespace sj::dem {

inline constexpr double kSpeciesDiameters[4] = {0.7, 0.8, 0.9, 1.0};

// Box side L from phi = sum(pi sigma^2 / 4) / L^2 for N/4 disks of each species.
double box_side(int64_t N, double phi);

// Packing fraction of a state: sum(pi sigma_i^2 / 4) / L^2.
double packing_fraction(const SystemState& s);

// Uniform random centres (species assigned by a seeded shuffle), zero momenta, strain 0. Overlaps
// are allowed here; prepare.hpp removes them.
Result<SystemState> random_configuration(int64_t N, double phi, uint64_t seed);

}  // namespace sj::dem
