// Deterministic chunked reductions for the kinetic observables.
#include "common/dem/observables.hpp"

#include <algorithm>
#include <vector>

#include "common/dem/thread_team.hpp"

namespace sj::dem {
namespace {

constexpr int64_t kChunk = 1024;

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

}  // namespace sj::dem
