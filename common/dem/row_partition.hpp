// How the rows of the half list are split between threads: contiguous ranges of whole chunks,
// so each thread owns the disks of its range (it alone writes their forces) and the stress
// chunks never straddle two threads. One definition for the list (which finds the pairs that
// cross into a range) and the force kernel (which walks the ranges).
#pragma once
#include <algorithm>
#include <cstdint>

namespace sj::dem {

// Rows per chunk of the stress sum: fixed, so the sum's order is the same for any thread count.
inline constexpr int64_t kRowChunk = 256;

struct RowRange {
  int64_t begin = 0, end = 0;
};

// Range of part t of `parts` over n rows.
inline RowRange row_range(int64_t n, int parts, int t) {
  const int64_t chunks = (n + kRowChunk - 1) / kRowChunk;
  const int64_t c0 = chunks * t / parts, c1 = chunks * (t + 1) / parts;
  return {std::min(n, c0 * kRowChunk), std::min(n, c1 * kRowChunk)};
}

// The part that owns row i (inverse of row_range).
inline int row_owner(int64_t n, int parts, int64_t i) {
  int t = 0;
  while (t + 1 < parts && row_range(n, parts, t + 1).begin <= i) ++t;
  return t;
}

}  // namespace sj::dem
