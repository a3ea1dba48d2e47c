// Verlet half list (pairs i < j in storage order) built from a Lees-Edwards-aware cell list,
// rebuilt by a displacement criterion. Rows are sorted, so force sums have a canonical order
// that does not depend on when the list was built (docs/engine.md "Determinism").
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/dem/box.hpp"
#include "common/util/result.hpp"

namespace sj::dem {

struct NeighborList {
  double skin = 0.3;
  double r_list_max = 0;          // largest sigma_ij + skin
  std::vector<int32_t> row_start; // n + 1 offsets into partner
  std::vector<int32_t> partner;   // j > i, ascending within each row
  // Transpose: for each j, the pair indices k whose partner is j, ascending in k (= in row i).
  std::vector<int32_t> in_start;
  std::vector<int32_t> in_pair;
  bool brute_force = false;       // fewer than 4 cells across: all pairs are checked
  int64_t builds = 0;
  // Rebuild criterion state: bound on any disk's non-affine displacement since the build.
  double drift_bound = 0;
  double strain_at_build = 0;

  std::size_t pairs() const { return partner.size(); }
};

// Builds the list for n disks at the given strain. Error when the box is too small for a unique
// minimum image (L < 2 r_list_max).
Status build_neighbor_list(const double* x, const double* y, const double* diameter, int64_t n,
                           const LeesEdwardsBox& box, double strain, NeighborList& list);

// True when some pair may have come closer than the list guarantees: twice the displacement bound
// (both disks moved) plus the affine change |delta gamma| * r_list_max reaches the skin.
inline bool needs_rebuild(const NeighborList& list, double strain) {
  const double dgamma = strain - list.strain_at_build;
  const double affine = (dgamma < 0 ? -dgamma : dgamma) * list.r_list_max;
  return 2.0 * list.drift_bound * (1.0 + (dgamma < 0 ? -dgamma : dgamma)) + affine >= list.skin;
}

// Storage order that puts disks of one cell together (row-major cells, id order inside a cell),
// for memory locality. Returns perm with new_index -> old_index.
std::vector<int64_t> spatial_order(const double* x, const double* y, int64_t n, double L,
                                   double cell_size);

}  // namespace sj::dem
