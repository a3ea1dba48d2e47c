// retain_freed_memory (memory_policy.hpp): a large block comes from the heap and stays there once
// freed, so the next block of that size touches no new pages.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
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

}  // namespace
}  // namespace sj::util
