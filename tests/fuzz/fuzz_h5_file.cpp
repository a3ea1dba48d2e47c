// A worker's HDF5 inputs as bytes: an --init file (user-made, often by h5py), a checkpoint
// downloaded from the server, a result file. The bytes go to a temporary file and through every
// sj::h5 reader, first in a child process as the worker reads them; H5Error is the one allowed
// refusal. libhdf5 itself is not instrumented, so mutations find their way mostly through the
// seeds (tests/fuzz/make_h5_seeds.py writes files with the shapes, classes and attribute kinds a
// reader must refuse).
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/h5/h5_layout.hpp"
#include "common/h5/isolated_read.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

std::string scratch_file() {
  const char* dir = std::getenv("TMPDIR");
  static const std::string path =
      std::string(dir && *dir ? dir : "/tmp") + "/sj_fuzz_h5_" + std::to_string(::getpid()) + ".h5";
  return path;
}

template <typename F>
void refused_or_fine(F&& read) {
  try {
    read();
  } catch (const sj::h5::H5Error& e) {
    sj::fuzz::require(std::string(e.what()).size() > 0, "H5Error without a message");
  }
}

// Every input is read first in a child process, as the worker reads --init files and checkpoints
// (isolated_read.hpp), here all three readers in one child (a fork under ASan costs tens of ms).
// libhdf5's own failures on a corrupt file (a fault, memory without bound, a loop) end there as
// an IsolatedReadError, and the input is done: the worker would refuse it the same way. What the
// child must not do is report a fault of ours: a sanitizer's report (its exit status) or an
// exception that is not an H5Error. A raw fault in the child is counted as libhdf5's: the child
// cannot tell whose it was, and ASan reports most faults of ours (overflows, use after free)
// before they become one. If the child came through, the same reads run here, under the
// fuzzer's coverage and ASan, with the checks below.
bool child_came_through(const std::string& path) {
  using Cause = sj::h5::IsolatedReadError::Cause;
  // Well under the fuzzer's -timeout and -rss_limit_mb: the seeds are a few kB and read in
  // milliseconds; a runaway allocation is stopped after about a second under ASan.
  constexpr sj::h5::ReadLimits kLimits{uint64_t(128) << 20, 4.0};
  auto all_readers = [](const std::string& p) {
    refused_or_fine([&] { (void)sj::h5::read_config(p); });
    refused_or_fine([&] { (void)sj::h5::read_series(p); });
    refused_or_fine([&] { (void)sj::h5::read_checkpoint(p); });
  };
  try {
    sj::h5::probe_read(path, all_readers, kLimits);
    return true;
  } catch (const sj::h5::IsolatedReadError& e) {
    sj::fuzz::require(e.cause != Cause::kExitStatus,
                      std::string("a sanitizer report in the child read: ") + e.what());
    sj::fuzz::require(e.cause != Cause::kException,
                      std::string("an exception other than H5Error in the child read: ") +
                          e.what());
    sj::fuzz::require(e.cause != Cause::kSystem, std::string("no child read: ") + e.what());
    // An invariant of ours broken in the child aborts it (fuzz_check.hpp); libhdf5 does not
    // abort (Debian builds it without its assertions).
    sj::fuzz::require(!(e.cause == Cause::kSignal && e.detail == SIGABRT),
                      std::string("the child read aborted: ") + e.what());
    return false;
  }
}

void check_state(const sj::dem::SystemState& s) {
  const size_t n = s.size();
  sj::fuzz::require(n >= 2 && s.y.size() == n && s.px.size() == n && s.py.size() == n &&
                        s.omega.size() == n && s.diameter.size() == n,
                    "state with inconsistent per-disk arrays");
  sj::fuzz::require(std::isfinite(s.L) && s.L > 0, "state with a bad box");
  for (size_t i = 0; i < n; ++i)
    sj::fuzz::require(s.x[i] >= 0 && s.x[i] < s.L && s.y[i] >= 0 && s.y[i] < s.L &&
                          s.diameter[i] > 0,
                      "accepted disk outside the box or without size");
  for (const auto& c : s.contacts)
    sj::fuzz::require(0 <= c.i && c.i < c.j && c.j < int64_t(n), "accepted contact out of range");
}

}  // namespace

// libhdf5 sizes some buffers from the file's metadata; on a corrupt file it asks malloc for
// gigabytes to petabytes, gets NULL or untouched pages (in production) and fails the call, which
// is the behaviour we rely on. ASan would abort at the request instead, and a request it grants
// costs it a poisoned shadow of an eighth of the size: an 8 GiB object header (seed
// config_header_asks_8gib) took 1 GB and 20 s, where production refuses the file in 10 ms. So
// malloc returns NULL past 2 GiB, twice the most our readers allocate (kMaxReadElements
// doubles); our own code allocates with operator new, which ASan still reports past that size.
// libhdf5 also leaks a few bytes on some of those error paths: its leaks are not ours to fix.
// (scripts/fuzz.sh raises libFuzzer's -malloc_limit_mb to match.)
extern "C" const char* __asan_default_options() {
  return "allocator_may_return_null=1:max_allocation_size_mb=2048";
}
extern "C" const char* __lsan_default_suppressions() { return "leak:libhdf5\n"; }
// libhdf5 itself overreads a heap buffer (a memcpy in H5O__msg_iterate_real under H5Aexists) on
// some corrupt object headers; the fault is in the library, which this target does not build and
// cannot fix, so ASan's memcpy interceptor is not to report it when libhdf5 calls it
// (tests/fuzz/README.md, "Tolerated").
extern "C" const char* __asan_default_suppressions() { return "interceptor_via_lib:libhdf5\n"; }

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = scratch_file();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) sj::fuzz::broken("cannot write " + path);
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  if (!child_came_through(path)) {
    std::remove(path.c_str());
    return 0;
  }
  refused_or_fine([&] { check_state(sj::h5::read_config(path)); });
  refused_or_fine([&] { (void)sj::h5::read_series(path); });
  refused_or_fine([&] {
    auto c = sj::h5::read_checkpoint(path);
    check_state(c.state);
    sj::fuzz::require(c.resume.steps >= 0, "accepted checkpoint with negative steps");
  });
  std::remove(path.c_str());
  return 0;
}
