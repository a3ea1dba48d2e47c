// How a worker process asks the C library to manage its heap (docs/performance.md "Page faults").
#pragma once
#include <cstddef>

namespace sj::util {

// Keeps the memory a run frees for the run's next allocations instead of handing it back to the
// kernel: large blocks come from the heap rather than from mappings of their own, and the heap's
// top is never trimmed. A block start and a list rebuild free and allocate arrays of the system's
// size; with glibc's defaults each such array above its (adaptive) mapping threshold is a fresh
// mapping, and every page of it faults again on first touch, which costs about 8 us a page on the
// development VM (bench/page_faults). The price is that the process's resident memory stays at
// its peak until it exits: a serving worker keeps the memory of its largest job (and what its
// heaps lost to fragmentation). A child read of a file from outside hands the kept memory back
// first (h5/isolated_read.hpp), so that the child's memory watch sees what the child uses.
// All threads allocate from the one heap that reserve_heap prepares (the engine's helpers
// allocate only at list builds and analyses, so they hardly contend for it).
// Returns false where the allocator did not take the settings (not glibc, or a sanitizer's).
bool retain_freed_memory();

// Room for `bytes` more at the top of the heap, marked for transparent huge pages (madvise), so
// that the next allocations of about that much fault in 2 MiB pages instead of 4 KiB ones: the
// first touch of a job's memory then costs a fraction (docs/performance.md "Page faults"). A room
// it grows ends on a huge page's boundary. The room is address space until touched, at most
// 1 GiB - 4 MiB (below the trim threshold); growth of the heap past it comes in small pages.
// True when the top holds the room (made now, or already there); the mark is inert where the
// kernel's huge-page mode is "never". False, doing nothing, unless retain_freed_memory is in
// effect; with SHEARJAM_HUGE_PAGES=0 in the environment (where the kernel's compaction for huge
// pages stalls, docs/performance.md); or where the heap could not be grown as one block. Call it
// while no other thread allocates: it changes the allocator's settings for a moment.
bool reserve_heap(std::size_t bytes);

}  // namespace sj::util
