// glibc's knobs behind retain_freed_memory (memory_policy.hpp).
#include "common/util/memory_policy.hpp"

#include <cstdlib>  // defines __GLIBC__ where the C library is glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace sj::util {

bool retain_freed_memory() {
#if defined(__GLIBC__)
  // 32 MiB: the largest mapping threshold glibc before 2.35 accepts on 64-bit systems
  // (HEAP_MAX_SIZE / 2). Setting it also stops glibc from moving the threshold. Per-disk arrays
  // stay below it up to four million disks. The trim threshold: never, in effect.
  const bool mapped = mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
  const bool trimmed = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
  return mapped && trimmed;
#else
  return false;
#endif
}

}  // namespace sj::util
