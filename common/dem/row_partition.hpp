// How the rows of the half list are split between threads: contiguous ranges of whole chunks,
// so each thread owns the disks of its range (it alone writes their forces) and the stress
// chunks never straddle two threads. The list keeps the bounds in use (NeighborList::part_bounds):
// an even split at first, then balanced by the measured speed of each part, since a range's
// results do not depend on where the bounds lie (docs/performance.md "Threads").
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

namespace sj::dem {

// Rows per chunk of the stress sum: fixed, so the sum's order is the same for any thread count.
inline constexpr int64_t kRowChunk = 256;

struct RowRange {
  int64_t begin = 0, end = 0;
};

// Range of part t of `parts` over n rows, even split.
inline RowRange row_range(int64_t n, int parts, int t) {
  const int64_t chunks = (n + kRowChunk - 1) / kRowChunk;
  const int64_t c0 = chunks * t / parts, c1 = chunks * (t + 1) / parts;
  return {std::min(n, c0 * kRowChunk), std::min(n, c1 * kRowChunk)};
}

// The even split as bounds: parts + 1 values from 0 to n.
std::vector<int64_t> even_bounds(int64_t n, int parts);

// Bounds that move each part's share of rows halfway towards its share of the measured speed
// (rows per second of force work since the last call), in whole chunks, at least one chunk a part
// where there are enough. The bounds as they are when a part has no rows or no time measured.
std::vector<int64_t> balanced_bounds(const std::vector<int64_t>& bounds,
                                     const std::vector<double>& seconds);

// The part of `bounds` that holds row i.
inline int part_of(const std::vector<int64_t>& bounds, int64_t i) {
  return int(std::upper_bound(bounds.begin(), bounds.end(), i) - bounds.begin()) - 1;
}

}  // namespace sj::dem
