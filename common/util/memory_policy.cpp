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
  // Below the trim threshold (retain_freed_memory): a larger top would be trimmed at the next
  // free. A job past it (about 3.3 million disks) has the rest in small pages.
  bytes = std::min(bytes, (std::size_t(1) << 30) - 2 * kHugePage);
  const std::size_t top = mallinfo2().keepcost;
  if (top >= bytes) return true;  // the room is there (marked when it was made)
  // glibc 2.36 sysmalloc, for a request that no free block can serve: the break moves by the
  // request's chunk + MINSIZE + M_TOP_PAD - top, in whole pages. The request is top + the room
  // (so that only a free block as large as the room could serve it, and then the heap holds the
  // room already), kept off a mapping of its own for the moment (M_MMAP_MAX 0); the pad takes
  // the break to a huge page's boundary, where the heap's next growth would start: a page that
  // straddles two mappings stays small. Freed, the block is the top.
  const std::size_t request = bytes;  // the top and the room it lacks
  const std::size_t chunk = (request + sizeof(std::size_t) + 15) & ~std::size_t(15);
  const std::size_t growth = chunk + 4 * sizeof(std::size_t) - top;
  const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const std::uintptr_t new_end = (end + growth + kHugePage - 1) & ~std::uintptr_t(kHugePage - 1);
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TOP_PAD, int(new_end - end - growth));  // under 2 MiB
  void* volatile grow = std::malloc(request);       // volatile: kept
  const auto block = reinterpret_cast<std::uintptr_t>(grow);
  std::free(grow);
  mallopt(M_TOP_PAD, 128 << 10);  // glibc's defaults (the worker sets no others)
  mallopt(M_MMAP_MAX, 65536);
  // The room is the top block only if the request grew a contiguous heap: the freed block then
  // starts the top (its header 2 words before it), and the top ends at the break.
  const auto brk = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const std::size_t room = mallinfo2().keepcost;
  if (block == 0 || room < bytes || block - 2 * sizeof(std::size_t) + room != brk) return false;
  const std::uintptr_t start = (brk - room + kHugePage - 1) & ~std::uintptr_t(kHugePage - 1);
  if (start < brk) madvise(reinterpret_cast<void*>(start), brk - start, MADV_HUGEPAGE);
  return true;  // made; the mark is inert where the kernel has no huge pages
#else
  (void)bytes;
  return false;
#endif
}

}  // namespace sj::util
