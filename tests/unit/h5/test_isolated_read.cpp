// The isolated readers (isolated_read.hpp) against files that break libhdf5 itself, kept as fuzz
// inputs, and against child reads made to fail in each way the watch must catch.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/h5/isolated_read.hpp"
#include "common/util/memory_policy.hpp"

namespace sj::h5 {
namespace {

using Cause = IsolatedReadError::Cause;

std::string fuzz_file(const std::string& rel) {
  return std::string(SJ_SOURCE_DIR) + "/tests/fuzz/" + rel;
}

// The cause, and the text: the file and the words that say what happened.
void expect_isolated_error(const std::function<void()>& read, Cause cause,
                           std::initializer_list<std::string> needles) {
  try {
    read();
    ADD_FAILURE() << "the read did not throw";
  } catch (const IsolatedReadError& e) {
    EXPECT_EQ(int(e.cause), int(cause)) << e.what();
    for (const auto& n : needles)
      EXPECT_NE(std::string(e.what()).find(n), std::string::npos)
          << "'" << n << "' not in: " << e.what();
  }
}

// A mutated /config whose symbol table's local heap has a free list that loops: libhdf5 allocates
// without end inside H5Lexists (12 GB in a minute when read in-process). Found by a 15-minute
// fuzz_h5_file run on 2026-12-18.
TEST(IsolatedRead, LibraryAllocatingWithoutEndIsStoppedAtTheLimit) {
  const std::string path = fuzz_file("corpus/h5_file/config_local_heap_loops");
  expect_isolated_error(
      [&] {
        read_config_isolated(path, ReadLimits{uint64_t(64) << 20, 60});
      },
      Cause::kMemory, {path, "more than 64 MiB of memory"});
}

// A checkpoint whose job_spec string points into the global heap at a wild address: libhdf5
// faults on it inside H5Aread. In-process that killed the worker; isolated, it is an error.
// Under ASan the child's memcpy interceptor reports the wild copy before the fault, and the child
// ends as the sanitizer ends a process: with its exit status, or by abort (abort_on_error=1, as
// scripts/sanitize.sh runs the tests).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SJ_UNDER_ASAN 1
#endif
#endif
TEST(IsolatedRead, LibraryFaultIsAnErrorNotACrash) {
  const std::string path = fuzz_file("corpus/h5_file/checkpoint_wild_heap_reference");
#ifdef SJ_UNDER_ASAN
  try {
    read_checkpoint_isolated(path);
    ADD_FAILURE() << "the read did not throw";
  } catch (const IsolatedReadError& e) {
    EXPECT_TRUE(e.cause == Cause::kExitStatus || (e.cause == Cause::kSignal && e.detail == SIGABRT))
        << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
#else
  expect_isolated_error([&] { read_checkpoint_isolated(path); }, Cause::kSignal,
                        {path, "crashed on it", "signal 11"});
#endif
}

// Files libhdf5 reads safely come out as they do in-process: the data, or the reader's refusal.
TEST(IsolatedRead, SafeFilesReadAsInProcess) {
  const std::string ok = fuzz_file("corpus/h5_file/checkpoint_ok");
  const Checkpoint a = read_checkpoint(ok), b = read_checkpoint_isolated(ok);
  EXPECT_EQ(a.resume.steps, b.resume.steps);
  EXPECT_EQ(a.job_spec_json, b.job_spec_json);
  EXPECT_EQ(a.state.x, b.state.x);
  EXPECT_EQ(a.state.diameter, b.state.diameter);
  const std::string huge = fuzz_file("corpus/h5_file/position_huge_unwritten");
  try {
    read_config_isolated(huge);
    ADD_FAILURE() << "accepted " << huge;
  } catch (const IsolatedReadError& e) {
    ADD_FAILURE() << "the child did not come through: " << e.what();
  } catch (const H5Error& e) {
    EXPECT_NE(std::string(e.what()).find("more than this reader accepts"), std::string::npos)
        << e.what();
  }
}

// The watch itself, with readers that misbehave on purpose: `read` run as the child's reader of a
// file libhdf5 reads safely, under a 64 MiB budget and `seconds`.
void expect_misbehaving_reader_stopped(const std::function<void(const std::string&)>& read,
                                       double seconds, Cause cause,
                                       std::initializer_list<std::string> needles) {
  const std::string path = fuzz_file("corpus/h5_file/checkpoint_ok");
  expect_isolated_error(
      [&] {
        probe_read(path, read, ReadLimits{uint64_t(64) << 20, seconds});
      },
      cause, needles);
}

void sleep_forever(const std::string&) {
  for (;;) std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

TEST(IsolatedRead, ChildPastItsTimeIsKilled) {
  expect_misbehaving_reader_stopped(sleep_forever, 0.3, Cause::kTime,
                                    {fuzz_file("corpus/h5_file/checkpoint_ok"), "more than 0.3 s"});
}

TEST(IsolatedRead, ChildTouchingMoreThanItsMemoryIsKilled) {
  expect_misbehaving_reader_stopped(
      [](const std::string&) {
        std::vector<std::vector<char>> held;
        for (;;) held.emplace_back(size_t(16) << 20, char(1));  // touched, 16 MiB a time
      },
      60, Cause::kMemory, {"more than 64 MiB of memory"});
}

// A worker keeps the heap it frees resident (util::retain_freed_memory). A child that allocated
// into that kept memory would not grow its resident count, and could take all of it past its
// limit unseen: probe_read hands the kept memory back before it forks.
TEST(IsolatedRead, MemoryTheProcessKeptFreeCountsAgainstTheChild) {
  util::retain_freed_memory();  // under ASan it takes no settings: then the plain limit is tested
  {
    // 192 MiB freed, kept resident in the heap (blocks below the 32 MiB mapping threshold).
    std::vector<std::vector<char>> held;
    for (int k = 0; k < 12; ++k) held.emplace_back(size_t(16) << 20, char(1));
  }
  expect_misbehaving_reader_stopped(
      [](const std::string& p) {
        std::vector<std::vector<char>> held;  // 160 MiB, written
        for (int k = 0; k < 10; ++k) held.emplace_back(size_t(16) << 20, char(2));
        sleep_forever(p);
      },
      20, Cause::kMemory, {"more than 64 MiB of memory"});
}

TEST(IsolatedRead, ChildThrowingSomethingElseIsReported) {
  const std::string path = fuzz_file("corpus/h5_file/checkpoint_ok");
  expect_isolated_error(
      [&] {
        probe_read(path, [](const std::string&) { throw std::logic_error("not an H5Error"); });
      },
      Cause::kException, {"unexpected error"});
}

// The child's own refusal is not a failure of the child: the parent's read refuses again.
TEST(IsolatedRead, ChildRefusalIsNotAnIsolationError) {
  const std::string path = fuzz_file("corpus/h5_file/checkpoint_ok");
  EXPECT_NO_THROW(probe_read(path, [](const std::string&) { throw H5Error("refused"); }));
}

}  // namespace
}  // namespace sj::h5
