// glibc's knobs behind retain_freed_memory and reserve_heap (memory_policy.hpp).
#include "common/util/memory_policy.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>  // defines __GLIBC__ where the C library is glibc
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace sj::util {
namespace {

bool g_retained = false;  // retain_freed_memory took effect

bool huge_pages_refused() {
  const char* v = std::getenv("SHEARJAM_HUGE_PAGES");
  return v && std::strcmp(v, "0") == 0;
}

}  // namespace

bool retain_freed_memory() {
#if defined(__GLIBC__)
  // 32 MiB: the largest mapping threshold glibc before 2.35 accepts on 64-bit systems
  // (HEAP_MAX_SIZE / 2). Setting it also stops glibc from moving the threshold. Per-disk arrays
  // stay below it up to four million disks. The trim threshold: never, in effect.
  const bool mapped = mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
  const bool trimmed = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
  // One arena: a helper thread's allocations then come from the heap reserve_heap prepared, not
  // from a heap of its own in small pages.
  mallopt(M_ARENA_MAX, 1);
  g_retained = mapped && trimmed;
  return g_retained;
#else
  return false;
#endif
}

bool reserve_heap(std::size_t bytes) {
#if defined(__GLIBC__)
  if (!g_retained || huge_pages_refused()) return false;
  constexpr std::size_t kHugePage = std::size_t(2) << 20;
  if (const std::size_t top = mallinfo2().keepcost; top < bytes) {
    // glibc grows the heap by what a request lacks plus M_TOP_PAD (glibc 2.36 sysmalloc: the
    // break moves by request size + pad + MINSIZE - top, in whole pages). A request larger than
    // the top block, kept off mappings of its own for the moment, makes it grow now (unless a
    // free block elsewhere can serve it: then the heap holds that much already); freed, it and
    // the pad become the top. The pad is chosen to end the heap on a huge page's boundary, where
    // its next growth would start: a page that straddles two mappings stays small.
    const std::size_t request = top + (std::size_t(1) << 20);
    const std::size_t chunk = (request + sizeof(std::size_t) + 15) & ~std::size_t(15);
    const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
    const std::size_t want = std::min<std::size_t>(bytes - top, std::size_t(1) << 30);
    const std::uintptr_t new_end =
        (end + want + chunk + kHugePage) & ~std::uintptr_t(kHugePage - 1);
    const std::size_t pad = new_end - end - (chunk + 4 * sizeof(std::size_t) - top);
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TOP_PAD, int(pad));
    void* volatile grow = std::malloc(request);  // volatile: kept
    std::free(grow);
    mallopt(M_TOP_PAD, 128 << 10);  // glibc's defaults
    mallopt(M_MMAP_MAX, 65536);
  }
  // The heap's top block ends at the program break; its whole huge pages get the mark (the
  // kernel keeps it on these pages only: later growth is a mapping of its own).
  const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const std::uintptr_t top = end - std::min<std::uintptr_t>(mallinfo2().keepcost, end);
  const std::uintptr_t start = (top + kHugePage - 1) & ~std::uintptr_t(kHugePage - 1);
  if (start + kHugePage > end) return false;
  return madvise(reinterpret_cast<void*>(start), end - start, MADV_HUGEPAGE) == 0;
#else
  (void)bytes;
  return false;
#endif
}

}  // namespace sj::util
