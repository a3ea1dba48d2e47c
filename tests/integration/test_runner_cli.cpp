// `shearjam-worker run` / `forces` command line: help, usage errors (exit 2), bad job files and
// bad --init files (exit 1, one stderr line naming the field), and nothing written on failure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common/dem/state.hpp"
#include "common/h5/h5_layout.hpp"
#include "tests/integration/runner_test_util.hpp"

namespace sj::runner_test {
namespace {

bool contains(const std::string& hay, const std::string& needle) {
  return hay.find(needle) != std::string::npos;
}

TEST(RunnerCli, HelpExitsZeroWithUsageOnStdout) {
  Scratch s;
  for (const char* sub : {"run --help", "forces --help", "run -h", "--help"}) {
    auto r = s.worker(sub);
    EXPECT_EQ(r.status, 0) << sub;
    EXPECT_TRUE(contains(r.out, "usage")) << sub << ": " << r.out;
  }
}

TEST(RunnerCli, UsageErrorsExitTwoNamingTheOption) {
  Scratch s;
  write_text(s.file("job.json"), tiny_sllod_job());
  const std::string job = quote(s.file("job.json"));
  struct Case {
    std::string args, needle;
  } cases[] = {
      {"run", "exactly one JOB.json"},
      {"run " + job, "--out"},
      {"run " + job + " --out", "--out: needs a value"},
      {"run " + job + " --out x.h5 --frobnicate 3", "--frobnicate: unknown option"},
      {"run " + job + " --out x.h5 --threads 0", "--threads"},
      {"run " + job + " --out x.h5 --threads two", "--threads"},
      {"run " + job + " --out a.h5 --out b.h5", "more than once"},
      {"forces", "exactly one CONFIG.h5"},
      {"forces c.h5 --out o.h5 --mu -1", "--mu"},
      {"forces c.h5 --out o.h5 --gamma-dot nan", "--gamma-dot"},
      {"forces c.h5 --out o.h5 --contact '{\"k_n\":1,\"spring\":2}'",
       "--contact.spring: unknown field"},
      {"forces c.h5 --out o.h5 --contact '{\"k_n\":0}'", "--contact.k_n"},
      {"forces c.h5 --out o.h5 --contact '{\"k_n\":'", "--contact: invalid JSON"},
  };
  for (const auto& c : cases) {
    auto r = s.worker(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\nstderr: " << r.err;
    EXPECT_TRUE(contains(r.err, c.needle)) << c.args << "\nstderr: " << r.err;
  }
}

TEST(RunnerCli, BadJobFileExitsOneNamingTheFieldAndWritesNothing) {
  Scratch s;
  struct Case {
    std::string text, needle;
  } cases[] = {
      {"{\"phi\": 0.8, \"N\": 16,", "invalid JSON"},
      {R"({"phi": 1.5, "N": 16, "gamma_dot": 1e-3})", "field phi: must be in (0, 1)"},
      {R"({"phi": 0.8, "N": 18, "gamma_dot": 1e-3})", "field N:"},
      {R"({"phi": 0.8, "N": 16, "gamma_dot": 1e-3, "temperature": 1})",
       "field temperature: unknown field"},
      {R"({"phi": 0.8, "N": 16})", "field gamma_dot: is required"},
      {R"({"phi": 0.8, "N": 16, "gamma_dot": 1e-3, "contact": {"k_n": -1}})", "field contact.k_n"},
      {R"([1, 2])", "JSON object"},
  };
  const std::string out = s.file("r.h5");
  write_text(out, "an older result that must survive");
  for (const auto& c : cases) {
    write_text(s.file("job.json"), c.text);
    auto r = s.worker("run " + quote(s.file("job.json")) + " --out " + quote(out));
    EXPECT_EQ(r.status, 1) << c.text << "\nstderr: " << r.err;
    EXPECT_TRUE(contains(r.err, "job.json")) << r.err;
    EXPECT_TRUE(contains(r.err, c.needle)) << c.text << "\nstderr: " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  }
  EXPECT_EQ(read_text(out), "an older result that must survive");
  EXPECT_FALSE(std::filesystem::exists(out + ".tmp"));
  auto r = s.worker("run " + quote(s.file("missing.json")) + " --out " + quote(out));
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "missing.json")) << r.err;
}

class RunnerInit : public ::testing::Test {
 protected:
  // A real result file (N = 16, phi = 0.85) to use as --init.
  void SetUp() override {
    write_text(s.file("job.json"), tiny_sllod_job());
    auto r = s.worker("run " + quote(s.file("job.json")) + " --out " + quote(s.file("r.h5")));
    ASSERT_EQ(r.status, 0) << r.err;
  }
  ProcResult run_init(const std::string& job_text) {
    write_text(s.file("job2.json"), job_text);
    return s.worker("run " + quote(s.file("job2.json")) + " --out " + quote(s.file("r2.h5")) +
                    " --init " + quote(s.file("r.h5")));
  }
  Scratch s;
};

TEST_F(RunnerInit, MismatchingNGivesBothValues) {
  auto r = run_init(R"({"phi": 0.85, "gamma_dot": 1e-3, "N": 20, "strain_transient": 0,
                        "strain_measure": 0.02, "series_blocks": 4})");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "N = 16")) << r.err;
  EXPECT_TRUE(contains(r.err, "N = 20")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(s.file("r2.h5")));
}

TEST_F(RunnerInit, NotAMultipleOfFourIsCheckedAgainstTheFileNotRejectedOutright) {
  // N = 15 is allowed with --init; here it simply disagrees with the file's 16.
  auto r = run_init(R"({"phi": 0.85, "gamma_dot": 1e-3, "N": 15, "strain_transient": 0,
                        "strain_measure": 0.02, "series_blocks": 4})");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "N = 16")) << r.err;
  EXPECT_TRUE(contains(r.err, "N = 15")) << r.err;
}

TEST_F(RunnerInit, MismatchingPhiGivesBothValues) {
  auto r = run_init(R"({"phi": 0.84, "gamma_dot": 1e-3, "N": 16, "strain_transient": 0,
                        "strain_measure": 0.02, "series_blocks": 4})");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "packing fraction 0.85")) << r.err;
  EXPECT_TRUE(contains(r.err, "phi = 0.84")) << r.err;
}

TEST_F(RunnerInit, CorruptInitFileIsNamed) {
  write_text(s.file("r.h5"), "not hdf5 at all");
  auto r = run_init(R"({"phi": 0.85, "gamma_dot": 1e-3, "N": 16, "strain_transient": 0,
                        "strain_measure": 0.02, "series_blocks": 4})");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "r.h5")) << r.err;
  EXPECT_TRUE(contains(r.err, "not an HDF5 file")) << r.err;
}

// A file that makes libhdf5 itself allocate without end (a fuzz input: a /config whose local heap
// free list loops). Read in-process it took 12 GB in a minute; the worker reads --init files in
// a child process first and refuses this one in about two seconds, naming it.
TEST_F(RunnerInit, InitFileThatBreaksLibhdf5IsRefused) {
  std::filesystem::copy_file(
      std::string(SJ_SOURCE_DIR) + "/tests/fuzz/corpus/h5_file/config_local_heap_loops",
      s.file("r.h5"), std::filesystem::copy_options::overwrite_existing);
  auto r = run_init(R"({"phi": 0.85, "gamma_dot": 1e-3, "N": 16, "strain_transient": 0,
                        "strain_measure": 0.02, "series_blocks": 4})");
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "r.h5")) << r.err;
  EXPECT_TRUE(contains(r.err, "of memory")) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(s.file("r2.h5")));
}

TEST_F(RunnerInit, ForcesOnAMissingFileExitsOne) {
  auto r = s.worker("forces " + quote(s.file("nope.h5")) + " --out " + quote(s.file("f.h5")));
  EXPECT_EQ(r.status, 1);
  EXPECT_TRUE(contains(r.err, "nope.h5")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(s.file("f.h5")));
}

TEST(RunnerCli, FailedRunWritesNothingAndKeepsTheOldResult) {
  // Two unit disks in a box of side 1.9 (< 2 diameters): too small for a unique minimum image,
  // which the engine reports as a failed job (not a crash, not a result).
  Scratch s;
  dem::SystemState st;
  dem::resize_state(st, 2);
  st.L = 1.9;
  st.x = {0.4, 1.4};
  st.y = {0.4, 1.4};
  st.diameter = {1.0, 1.0};
  h5::write_result(s.file("small.h5"), st, {}, {}, "{}", 0.0);
  char job[256];
  std::snprintf(job, sizeof job,
                R"({"phi": %.17g, "gamma_dot": 1e-3, "N": 2, "strain_transient": 0,
                    "strain_measure": 0.01, "series_blocks": 4})",
                2 * 3.14159265358979323846 / 4.0 / (1.9 * 1.9));
  write_text(s.file("job.json"), job);
  write_text(s.file("r.h5"), "an older result that must survive");
  auto r = s.worker("run " + quote(s.file("job.json")) + " --out " + quote(s.file("r.h5")) +
                    " --init " + quote(s.file("small.h5")));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "job failed, no result written")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_TRUE(read_text(s.file("r.h5")) == "an older result that must survive");
  EXPECT_FALSE(std::filesystem::exists(s.file("r.h5.tmp")));
}

}  // namespace
}  // namespace sj::runner_test
