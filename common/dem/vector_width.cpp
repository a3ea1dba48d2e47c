// The vector width in use (vector_width.hpp): the CPU's widest unless the environment or a test
// asks for a narrower one.
#include "common/dem/vector_width.hpp"

#include <atomic>
#include <cstdlib>
#include <cstring>

namespace sj::dem {
namespace {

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

VectorWidth detail::choose_vector_width() {
  const VectorWidth w = from_environment();
  detail::g_vector_width.store(int(w), std::memory_order_relaxed);
  return w;
}

bool runs_vector_width(VectorWidth w) { return int(w) <= int(widest_supported()); }

VectorWidth set_vector_width(VectorWidth w) {
  const VectorWidth widest = widest_supported();
  const VectorWidth set = int(w) < int(widest) ? w : widest;
  detail::g_vector_width.store(int(set), std::memory_order_relaxed);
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
