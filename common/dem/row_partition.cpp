// Even and speed-balanced bounds of the thread ranges (row_partition.hpp).
#include "common/dem/row_partition.hpp"

#include <cmath>

namespace sj::dem {

std::vector<int64_t> even_bounds(int64_t n, int parts) {
  std::vector<int64_t> b(size_t(parts) + 1);
  for (int t = 0; t < parts; ++t) b[t] = row_range(n, parts, t).begin;
  b[parts] = n;
  return b;
}

std::vector<int64_t> balanced_bounds(const std::vector<int64_t>& bounds,
                                     const std::vector<double>& seconds) {
  const int parts = int(bounds.size()) - 1;
  if (parts < 2 || int(seconds.size()) != parts) return bounds;
  const int64_t n = bounds[parts];
  std::vector<double> speed(parts);
  double total_speed = 0;
  for (int t = 0; t < parts; ++t) {
    const int64_t rows = bounds[t + 1] - bounds[t];
    if (rows <= 0 || !(seconds[t] > 0) || !std::isfinite(seconds[t])) return bounds;
    speed[t] = double(rows) / seconds[t];
    total_speed += speed[t];
  }
  const int64_t chunks = (n + kRowChunk - 1) / kRowChunk;
  const int64_t min_chunks = chunks >= parts ? 1 : 0;
  std::vector<int64_t> out(size_t(parts) + 1, 0);
  double cum = 0;
  for (int t = 0; t + 1 < parts; ++t) {
    const double now = double(bounds[t + 1] - bounds[t]);
    const double target = double(n) * speed[t] / total_speed;
    cum += 0.5 * (now + target);
    int64_t c = std::llround(cum / double(kRowChunk));
    // Room for at least min_chunks in this part and in each part after it.
    c = std::max(c, out[t] / kRowChunk + min_chunks);
    c = std::min(c, chunks - min_chunks * (parts - 1 - t));
    out[t + 1] = std::min(n, c * kRowChunk);
  }
  out[parts] = n;
  return out;
}

}  // namespace sj::dem
