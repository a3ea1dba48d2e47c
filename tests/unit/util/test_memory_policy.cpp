// retain_freed_memory (memory_policy.hpp): a large block comes from the heap and stays there once
// freed, so the next block of that size touches no new pages. reserve_heap: room at the heap's
// top, marked for huge pages and ending on a huge page's boundary, that the next blocks come from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#include <unistd.h>
#endif

#include "common/util/memory_policy.hpp"

// ASan (scripts/sanitize.sh's build) replaces glibc's allocator and answers mallopt with 0.
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SJ_SANITIZED_ALLOCATOR 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define SJ_SANITIZED_ALLOCATOR 1
#endif

namespace sj::util {
namespace {

TEST(MemoryPolicy, LargeBlocksStayInTheHeapOnceFreed) {
#if defined(SJ_SANITIZED_ALLOCATOR)
  // ASan's allocator takes no settings: the policy must say so.
  EXPECT_FALSE(retain_freed_memory());
#elif defined(__GLIBC__)
  ASSERT_TRUE(retain_freed_memory());
  constexpr size_t kBlock = size_t(8) << 20;  // an array of a million doubles
  const size_t mapped_before = mallinfo2().hblkhd;
  char* p = static_cast<char*>(std::malloc(kBlock));
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, kBlock);
  // glibc's default would map a block this size on its own (threshold 128 KiB at first).
  EXPECT_LT(mallinfo2().hblkhd, mapped_before + kBlock);
  std::free(p);
  // Freed, it stays with the allocator: the heap's free bytes hold it, untrimmed.
  EXPECT_GE(mallinfo2().fordblks, kBlock);
#else
  EXPECT_FALSE(retain_freed_memory());
#endif
}

#if defined(__GLIBC__) && !defined(SJ_SANITIZED_ALLOCATOR)
// The mapping of /proc/self/smaps that holds addr: its VmFlags and AnonHugePages (kB).
struct Mapping {
  std::uintptr_t begin = 0, end = 0;
  std::string flags;
  long huge_kb = -1;
};
Mapping mapping_of(std::uintptr_t addr) {
  std::ifstream smaps("/proc/self/smaps");
  Mapping m, found;
  bool inside = false;
  for (std::string line; std::getline(smaps, line);) {
    unsigned long b = 0, e = 0;
    // A mapping's first line starts with its range; its fields ("Rss:", ...) with a name.
    if (std::sscanf(line.c_str(), "%lx-%lx ", &b, &e) == 2 && line.find(':') > 20) {
      inside = addr >= b && addr < e;
      if (inside) found = Mapping{b, e, "", -1};
    } else if (inside && line.rfind("AnonHugePages:", 0) == 0) {
      found.huge_kb = std::stol(line.substr(14));
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      found.flags = line.substr(8) + " ";
    }
  }
  return found;
}
#endif

// A whole file's text ("" when it cannot be read), and a number from /proc/vmstat.
std::string text_of(const char* path) {
  std::ifstream f(path);
  std::stringstream t;
  t << f.rdbuf();
  return t.str();
}
long vmstat(const std::string& key) {
  std::istringstream in(text_of("/proc/vmstat"));
  std::string k;
  long v = 0;
  while (in >> k >> v)
    if (k == key) return v;
  return -1;
}

TEST(MemoryPolicy, ReservedRoomIsTheHeapsTopInHugePages) {
#if defined(SJ_SANITIZED_ALLOCATOR) || !defined(__GLIBC__)
  EXPECT_FALSE(reserve_heap(size_t(64) << 20));  // no glibc heap to prepare
#else
  ASSERT_TRUE(retain_freed_memory());
  unsetenv("SHEARJAM_HUGE_PAGES");
  constexpr size_t kHuge = size_t(2) << 20;
  const size_t kRoom = mallinfo2().keepcost + (size_t(64) << 20);  // more than the top holds
  ASSERT_TRUE(reserve_heap(kRoom));
  const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const size_t room = mallinfo2().keepcost;
  EXPECT_GE(room, kRoom);
  EXPECT_EQ(end % kHuge, 0u) << "the next growth would start inside a huge page";
  // The kernel's huge-page mode, where it has them (the file is missing without them).
  std::string mode = text_of("/sys/kernel/mm/transparent_hugepage/enabled");
  if (!mode.empty() && mode.back() == '\n') mode.pop_back();
  const Mapping top = mapping_of(end - 1);
  if (!mode.empty()) {
    EXPECT_NE(top.flags.find(" hg "), std::string::npos) << "VmFlags:" << top.flags;
  }
  // Blocks of a job's size now come from that room, not from mappings of their own, and their
  // first touch faults whole huge pages where the kernel offers them.
  const long fallbacks_before = vmstat("thp_fault_fallback");
  std::vector<char*> blocks;
  for (int k = 0; k < 6; ++k) {
    blocks.push_back(static_cast<char*>(std::malloc(size_t(6) << 20)));
    const auto a = reinterpret_cast<std::uintptr_t>(blocks.back());
    EXPECT_GE(a, end - room);  // from the top block, not a mapping of its own
    EXPECT_LT(a, end);
    std::memset(blocks.back(), 1, size_t(6) << 20);
  }
  const long fallbacks = vmstat("thp_fault_fallback") - fallbacks_before;
  long huge_kb = 0;  // in the mappings that hold the blocks
  std::vector<std::uintptr_t> seen;
  for (char* b : blocks) {
    const Mapping m = mapping_of(reinterpret_cast<std::uintptr_t>(b) + (size_t(3) << 20));
    if (std::find(seen.begin(), seen.end(), m.begin) != seen.end()) continue;
    seen.push_back(m.begin);
    huge_kb += m.huge_kb;
  }
  const bool offered = !mode.empty() && mode.find("[never]") == std::string::npos &&
                       text_of("/proc/self/status").find("THP_enabled:\t0") == std::string::npos;
  std::printf(
      "THP mode: %s; the blocks' mappings hold %ld kB in huge pages; %ld fallbacks to small "
      "pages meanwhile\n",
      mode.empty() ? "(no huge pages in this kernel)" : mode.c_str(), huge_kb, fallbacks);
  // Where the kernel offers huge pages and had them to give (no fallback on the machine
  // meanwhile: memory too fragmented), the room's first touches got them.
  if (offered && fallbacks == 0) {
    EXPECT_GE(huge_kb, 8 * 1024);
  }
  for (char* b : blocks) std::free(b);
  // Refused by the environment: nothing grows.
  setenv("SHEARJAM_HUGE_PAGES", "0", 1);
  const size_t top_before = mallinfo2().keepcost;
  EXPECT_FALSE(reserve_heap(top_before + (size_t(256) << 20)));
  EXPECT_EQ(mallinfo2().keepcost, top_before);
  unsetenv("SHEARJAM_HUGE_PAGES");
#endif
}

}  // namespace
}  // namespace sj::util
