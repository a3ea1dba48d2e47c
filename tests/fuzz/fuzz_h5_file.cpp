// A worker's HDF5 inputs as bytes: an --init file (user-made, often by h5py), a checkpoint
// downloaded from the server, a result file. The bytes go to a temporary file and through every
// sj::h5 reader; H5Error is the one allowed refusal. libhdf5 itself is not instrumented, so
// mutations find their way mostly through the seeds (tests/fuzz/make_h5_seeds.py writes files
// with the shapes, classes and attribute kinds a reader must refuse).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/h5/h5_layout.hpp"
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
