// Deterministic chunked reductions for the kinetic observables.
#include "common/dem/observables.hpp"

#include <algorithm>
#include <vector>

namespace sj::dem {

KineticSums kinetic_sums(const double* px, const double* py, int64_t n, int threads) {
  constexpr int64_t kChunk = 1024;
  const int64_t nchunks = (n + kChunk - 1) / kChunk;
  std::vector<KineticSums> partial(nchunks);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (int64_t c = 0; c < nchunks; ++c) {
    KineticSums s;
    const int64_t end = std::min(n, (c + 1) * kChunk);
    for (int64_t i = c * kChunk; i < end; ++i) {
      s.pxpy += px[i] * py[i];
      s.p2 += px[i] * px[i] + py[i] * py[i];
    }
    partial[c] = s;
  }
  KineticSums total;
  for (const auto& s : partial) {
    total.pxpy += s.pxpy;
    total.p2 += s.p2;
  }
  return total;
}

}  // namespace sj::dem
