// Which vector width the engine's element-wise loops run at (docs/performance.md "Kernel").
// A loop body is written once and compiled for SSE2 (the x86-64 baseline), AVX2 and AVX-512;
// the widest the CPU supports runs, or the one SHEARJAM_VECTOR_WIDTH names (sse2, avx2, avx512),
// capped to the CPU. IEEE sums, products, quotients and square roots give the same bits in every
// width, and floating-point contraction is off project-wide, so the width changes speed only
// (tests/unit/dem/test_vector_width.cpp runs every width and compares bits).
#pragma once
#include <atomic>

namespace sj::dem {

enum class VectorWidth : int { kSse2 = 0, kAvx2 = 1, kAvx512 = 2 };

namespace detail {
inline constexpr int kWidthUnset = -1;
inline std::atomic<int> g_vector_width{kWidthUnset};
VectorWidth choose_vector_width();  // the first call's: the CPU's widest, or the environment's
}  // namespace detail

// The width in use (first call: the CPU's widest, or the environment's choice). Inline: every
// kernel call dispatches on it, a few hundred times a step.
inline VectorWidth vector_width() {
  const int w = detail::g_vector_width.load(std::memory_order_relaxed);
  return w == detail::kWidthUnset ? detail::choose_vector_width() : VectorWidth(w);
}

// Uses w from now on, capped to what this build and CPU run; returns the width set.
VectorWidth set_vector_width(VectorWidth w);

// Whether this build and this CPU can run w.
bool runs_vector_width(VectorWidth w);

const char* vector_width_name(VectorWidth w);

}  // namespace sj::dem

// SJ_VECTOR_VARIANTS(ret, name, params, args): defines `ret name params`, which runs
// name##_body args (an always_inline function) compiled for the width in use.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(SJ_NO_VECTOR_VARIANTS)
#define SJ_HAVE_VECTOR_VARIANTS 1
#define SJ_VECTOR_VARIANTS(ret, name, params, args)                                        \
  __attribute__((target("avx512f"))) ret name##_avx512 params { return name##_body args; } \
  __attribute__((target("avx2"))) ret name##_avx2 params { return name##_body args; }      \
  ret name##_sse2 params { return name##_body args; }                                      \
  ret name params {                                                                        \
    switch (::sj::dem::vector_width()) {                                                   \
      case ::sj::dem::VectorWidth::kAvx512:                                                \
        return name##_avx512 args;                                                         \
      case ::sj::dem::VectorWidth::kAvx2:                                                  \
        return name##_avx2 args;                                                           \
      default:                                                                             \
        return name##_sse2 args;                                                           \
    }                                                                                      \
  }
#else
#define SJ_HAVE_VECTOR_VARIANTS 0
#define SJ_VECTOR_VARIANTS(ret, name, params, args) \
  ret name params { return name##_body args; }
#endif
