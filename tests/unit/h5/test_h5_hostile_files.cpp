// Files found by tests/fuzz/fuzz_h5_file that crashed the readers, kept as regression tests. Each
// lives in the fuzz seed corpus (written by tests/fuzz/make_h5_seeds.py with h5py) and must now
// be refused with an H5Error that names the object, like any other malformed file.
#include <gtest/gtest.h>

#include <functional>
#include <initializer_list>
#include <string>

#include "common/h5/h5_layout.hpp"

namespace sj::h5 {
namespace {

std::string seed(const std::string& name) {
  return std::string(SJ_SOURCE_DIR) + "/tests/fuzz/corpus/h5_file/" + name;
}

void expect_refused(const std::function<void()>& read, std::initializer_list<std::string> needles) {
  try {
    read();
    ADD_FAILURE() << "the read did not throw";
  } catch (const H5Error& e) {
    const std::string msg = e.what();
    for (const auto& n : needles)
      EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
  }
}

// /config/position declared (2^40, 2), chunked and never written: a few kB of file, 16 TiB of
// fill values. The reader used to allocate for all of it (std::bad_alloc, not H5Error).
TEST(H5HostileFiles, HugeUnwrittenDatasetIsRefusedBeforeAllocating) {
  const std::string path = seed("position_huge_unwritten");
  expect_refused([&] { read_config(path); }, {"/config/position", "more than this reader accepts"});
}

// Every /series column declared with 2^36 rows: refused at the reader's element limit.
TEST(H5HostileFiles, HugeSeriesColumnIsRefused) {
  const std::string path = seed("series_huge_unwritten");
  expect_refused([&] { read_series(path); }, {"/series/strain", "more than this reader accepts"});
}

// /checkpoint@job_spec as an array of four fixed-length strings: H5Aread wrote all four into
// the buffer of one (a heap overflow ASan reported).
TEST(H5HostileFiles, StringAttributeArrayIsRefused) {
  const std::string path = seed("spec_fixed_string_array");
  expect_refused([&] { read_checkpoint(path); }, {"/checkpoint@job_spec", "must be a scalar"});
}

// The same with variable-length strings (h5py's default): four pointers written over one.
TEST(H5HostileFiles, VariableLengthStringAttributeArrayIsRefused) {
  const std::string path = seed("spec_vlen_string_array");
  expect_refused([&] { read_checkpoint(path); }, {"/checkpoint@job_spec", "must be a scalar"});
}

// A /config whose /config/velocity is a float type of about 400 MB an element (the fuzzer's
// mutation of a seed, kept as it was found): H5Dread allocated 4 GiB before it failed.
TEST(H5HostileFiles, HugeNumberTypeIsRefusedBeforeTheRead) {
  const std::string path = seed("config_huge_number_type");
  expect_refused([&] { read_config(path); }, {"/config/velocity", "at most 16 are accepted"});
}

// /config/position of five disks in chunks of 2^26 rows (1 GiB): libhdf5 reads a chunk whole,
// so reading five disks would allocate 1 GiB.
TEST(H5HostileFiles, HugeChunkIsRefusedBeforeTheRead) {
  const std::string path = seed("position_huge_chunk");
  expect_refused([&] { read_config(path); }, {"/config/position", "more than the 256 MiB"});
}

// A mutated object header of /config that declares itself 8 GiB long (the fuzzer's mutation,
// kept as found; CI's 8-second run on 2026-12-18T14:29Z). libhdf5 allocates the size before it
// finds that the header runs past the end of the file; the read must still end in an H5Error
// naming the group, not in an allocation failure.
TEST(H5HostileFiles, HeaderLongerThanTheFileIsRefused) {
  const std::string path = seed("config_header_asks_8gib");
  expect_refused([&] { read_config(path); }, {"/config", "addr overflow"});
  expect_refused([&] { read_checkpoint(path); }, {"/config"});
}

// The well-formed h5py files beside them still read: the checks refuse only what is wrong.
// checkpoint_vlen_spec holds job_spec as h5py's default, a variable-length UTF-8 string, which
// the reader could not convert before (found by the same seeds).
TEST(H5HostileFiles, WellFormedH5pyFilesStillRead) {
  EXPECT_EQ(read_config(seed("init_h5py")).size(), 5u);
  EXPECT_EQ(read_checkpoint(seed("checkpoint_vlen_spec")).job_spec_json, "{\"phi\":0.85}");
  EXPECT_EQ(read_checkpoint(seed("checkpoint_ok")).resume.steps, 1000);
  EXPECT_EQ(read_series(seed("result_ok")).size(), 3u);
}

}  // namespace
}  // namespace sj::h5
