// Deterministic chunked reductions for the kinetic observables.
#include "common/dem/observables.hpp"

#include <algorithm>
#include <vector>

namespace sj::dem {
namespace {

constexpr int64_t kChunk = 1024;

// Sums term(i) over i < n in fixed chunks, folded in chunk order.
template <class Term>
double chunked_sum(int64_t n, int threads, Term term) {
  const int64_t nchunks = (n + kChunk - 1) / kChunk;
  std::vector<double> partial(nchunks, 0.0);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (int64_t c = 0; c < nchunks; ++c) {
    double s = 0;
    const int64_t end = std::min(n, (c + 1) * kChunk);
    for (int64_t i = c * kChunk; i < end; ++i) s += term(i);
    partial[c] = s;
  }
  double total = 0;
  for (double s : partial) total += s;
  return total;
}

}  // namespace

KineticSums kinetic_sums(const double* px, const double* py, int64_t n, int threads) {
  KineticSums total;
  total.pxpy = chunked_sum(n, threads, [&](int64_t i) { return px[i] * py[i]; });
  total.p2 = chunked_sum(n, threads, [&](int64_t i) { return px[i] * px[i] + py[i] * py[i]; });
  return total;
}

double rotational_sum(const double* omega, const double* diameter, int64_t n, int threads) {
  return chunked_sum(n, threads, [&](int64_t i) {
    return 0.125 * diameter[i] * diameter[i] * omega[i] * omega[i];
  });
}

}  // namespace sj::dem
