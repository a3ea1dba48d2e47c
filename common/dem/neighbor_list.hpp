// Verlet half list (pairs i < j in storage order) built from a Lees-Edwards-aware cell list,
// rebuilt by a displacement criterion. Rows are sorted, so force sums have a canonical order
// that does not depend on when the list was built (docs/engine.md "Determinism").
// Two levels: the outer list (reach sigma_ij + skin) is rebuilt rarely; the near list, the outer
// pairs within sigma_ij + near_skin, is pruned from it every few dozen steps, so the force loop
// sees few pairs out of contact. Pairs out of contact add nothing, so pruning changes no bits.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/dem/box.hpp"
#include "common/dem/row_partition.hpp"
#include "common/dem/thread_team.hpp"
#include "common/util/result.hpp"

namespace sj::dem {

struct NeighborList {
  double skin = 0.3;
  double r_list_max = 0;           // largest sigma_ij + skin
  std::vector<int32_t> row_start;  // n + 1 offsets into partner
  std::vector<int32_t> partner;    // j > i, ascending within each row
  // Near list: a subsequence of the outer list (same rows, same order). near_slot is the pair's
  // index in partner, where per-pair values (tangential history) live; kept only with `slots`
  // (a frictionless run has no per-pair values: 4 bytes an outer pair less).
  bool slots = true;
  double near_skin = 0;   // set at build: kNearSkinFraction * skin
  double r_near_max = 0;  // largest sigma_ij + near_skin
  std::vector<int32_t> near_start;
  std::vector<int32_t> near_partner;
  std::vector<int32_t> near_slot;
  std::vector<int32_t> near_row;  // the row of each near pair: the force loop runs over pairs
  // sigma_ij = (d_i + d_j) / 2 of each near pair, as the prune computes it, up to
  // kListedSigmaMaxDisks disks (empty beyond): the force loop's gather then loads no diameters.
  std::vector<double> near_sigma;
  // Pairs that cross into another thread's rows (row_partition.hpp), built at each prune when
  // partitions > 1: for part t, cross_pair[cross_start[t] .. cross_start[t+1]) are the near-pair
  // indices q whose row lies before the part and whose partner lies in it, ascending in q (so
  // every partner sees them in row order), and cross_row the row of each.
  int partitions = 1;
  std::vector<int64_t> part_bounds;  // partitions + 1 row bounds (row_partition.hpp)
  std::vector<int32_t> cross_start;
  std::vector<int32_t> cross_pair;
  std::vector<int32_t> cross_row;
  bool brute_force = false;  // fewer than 4 cells across: all pairs are checked
  int64_t builds = 0;
  int64_t prunes = 0;
  // Rebuild criterion state: bound on any disk's non-affine displacement since the build.
  double drift_bound = 0;
  double strain_at_build = 0;
  // The same for the near list since its last prune.
  double near_drift_bound = 0;
  double strain_at_prune = 0;

  std::size_t pairs() const { return partner.size(); }
  RowRange part(int t) const { return {part_bounds[t], part_bounds[t + 1]}; }
  std::size_t near_pairs() const { return near_partner.size(); }
  // A step moved every disk by at most `bound` (non-affinely).
  void add_drift(double bound) {
    drift_bound += bound;
    near_drift_bound += bound;
  }
};

// Systems up to this many disks keep sigma_ij per near pair. The gather's two diameter loads by
// index cost more than one load in order while the disks are in cache: step loop 1.05x at
// N = 4000, 1.10x at 64000, 1.03x at 256000 (1 thread), 1.10x at 16000 on 2 threads; at
// 1,024,000 disks no gain (the loads wait on memory either way), where the array would cost
// 22 bytes a disk of peak memory (docs/performance.md "Kernel").
inline constexpr int64_t kListedSigmaMaxDisks = int64_t(1) << 18;

// Near skin as a fraction of the outer skin: a prune (one distance pass without sqrt over the
// outer list) every few dozen steps against a force loop with about one pair in six out of
// contact instead of one in two (docs/performance.md, "Kernel").
inline constexpr double kNearSkinFraction = 0.25;

// Builds the list (and its near list) for n disks at the given strain. `keep` (may be null): per
// outer pair, nonzero values (tangential history) keep a pair in the near list whatever its
// distance. Error when the box is too small for a unique minimum image (L < 2 r_list_max).
// The list's parts are listed and pruned on `team` when one is given (the same list either way).
Status build_neighbor_list(const double* x, const double* y, const double* diameter, int64_t n,
                           const LeesEdwardsBox& box, double strain, NeighborList& list,
                           const double* keep = nullptr, ThreadTeam* team = nullptr);

// Prunes the near list from the outer list at the current positions (same `keep` rule).
void prune_near_list(const double* x, const double* y, const double* diameter, int64_t n,
                     const LeesEdwardsBox& box, double strain, NeighborList& list,
                     const double* keep = nullptr, ThreadTeam* team = nullptr);

// True when a list of this skin, built at strain0 with this displacement bound since, may miss a
// pair: twice the bound (both disks moved) plus the affine change |delta gamma| * reach.
inline bool list_expired(double skin, double reach, double bound, double strain0, double strain) {
  const double dgamma = strain - strain0;
  const double adg = dgamma < 0 ? -dgamma : dgamma;
  return 2.0 * bound * (1.0 + adg) + adg * reach >= skin;
}

inline bool needs_rebuild(const NeighborList& list, double strain) {
  return list_expired(list.skin, list.r_list_max, list.drift_bound, list.strain_at_build, strain);
}

inline bool needs_prune(const NeighborList& list, double strain) {
  return list_expired(list.near_skin, list.r_near_max, list.near_drift_bound, list.strain_at_prune,
                      strain);
}

// Storage order that puts disks of one cell together (row-major cells, id order inside a cell),
// for memory locality. Returns perm with new_index -> old_index.
std::vector<int64_t> spatial_order(const double* x, const double* y, int64_t n, double L,
                                   double cell_size);

}  // namespace sj::dem
