// The vector width in use (vector_width.hpp): the CPU's widest unless the environment or a test
// asks for a narrower one.
#include "common/dem/vector_width.hpp"

#include <atomic>
#include <cstdlib>
#include <cstring>

namespace sj::dem {
namespace {

constexpr int kUnset = -1;
std::atomic<int> g_width{kUnset};

VectorWidth widest_supported() {
#if SJ_HAVE_VECTOR_VARIANTS
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return VectorWidth::kAvx512;
  if (__builtin_cpu_supports("avx2")) return VectorWidth::kAvx2;
#endif
  return VectorWidth::kSse2;
}

VectorWidth from_environment() {
  const VectorWidth widest = widest_supported();
  const char* env = std::getenv("SHEARJAM_VECTOR_WIDTH");
  if (!env || !*env) return widest;
  VectorWidth asked = widest;
  if (std::strcmp(env, "sse2") == 0) asked = VectorWidth::kSse2;
  if (std::strcmp(env, "avx2") == 0) asked = VectorWidth::kAvx2;
  if (std::strcmp(env, "avx512") == 0) asked = VectorWidth::kAvx512;
  return int(asked) < int(widest) ? asked : widest;
}

}  // namespace

VectorWidth vector_width() {
  int w = g_width.load(std::memory_order_relaxed);
  if (w == kUnset) {
    w = int(from_environment());
    g_width.store(w, std::memory_order_relaxed);
  }
  return VectorWidth(w);
}

bool runs_vector_width(VectorWidth w) { return int(w) <= int(widest_supported()); }

VectorWidth set_vector_width(VectorWidth w) {
  const VectorWidth widest = widest_supported();
  const VectorWidth set = int(w) < int(widest) ? w : widest;
  g_width.store(int(set), std::memory_order_relaxed);
  return set;
}

const char* vector_width_name(VectorWidth w) {
  switch (w) {
    case VectorWidth::kAvx512:
      return "avx512";
    case VectorWidth::kAvx2:
      return "avx2";
    default:
      return "sse2";
  }
}

}  // namespace sj::dem
