// Bad input files: corrupt, truncated, missing or wrong-shaped datasets and out-of-range values
// give an H5Error whose message names the file and the dataset, never a crash or garbage.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>

#include "common/h5/h5_handle.hpp"
#include "common/h5/h5_layout.hpp"
#include "tests/unit/h5/h5_test_util.hpp"

namespace sj::h5 {
namespace {

using testing::ScratchDir;

// The pieces of a /config group, written verbatim so a test can break exactly one of them.
struct RawConfig {
  int64_t N = 3;
  double L = 3.0;
  std::vector<double> position = {0.5, 0.5, 1.5, 1.5, 2.5, 2.5};
  std::vector<uint64_t> position_dims = {3, 2};
  std::vector<double> velocity = {0, 0, 0, 0, 0, 0};
  std::vector<double> omega = {0, 0, 0};
  std::vector<double> diameter = {1, 1, 1};
  std::vector<int64_t> pair;
  std::vector<double> ut;
  bool write_velocity = true;
};

void write_raw(const std::string& path, const RawConfig& c) {
  File f = File::create(path);
  Group g = f.create_group("config");
  g.set_attr("N", c.N);
  g.set_attr("L", c.L);
  g.set_attr("strain", 0.0);
  g.set_attr("time", 0.0);
  g.write_f64("position", c.position, c.position_dims);
  if (c.write_velocity) g.write_f64("velocity", c.velocity, {uint64_t(c.velocity.size() / 2), 2});
  g.write_f64("omega", c.omega, {c.omega.size()});
  g.write_f64("diameter", c.diameter, {c.diameter.size()});
  if (!c.pair.empty()) g.write_i64("contact_pair", c.pair, {c.pair.size() / 2, 2});
  if (!c.ut.empty()) g.write_f64("contact_ut", c.ut, {c.ut.size()});
}

// read_config must throw H5Error whose text contains every one of `needles`.
void expect_read_error(const std::string& path, std::initializer_list<std::string> needles) {
  try {
    read_config(path);
    ADD_FAILURE() << "read_config(" << path << ") did not throw";
  } catch (const H5Error& e) {
    const std::string msg = e.what();
    for (const auto& n : needles)
      EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
  }
}

std::string broken(const ScratchDir& dir, const std::function<void(RawConfig&)>& edit) {
  RawConfig c;
  edit(c);
  const std::string path = dir.file("bad.h5");
  write_raw(path, c);
  return path;
}

TEST(H5Errors, ValidRawConfigIsAccepted) {
  // Guards the tests below: each breaks exactly one thing of a file that is otherwise fine.
  ScratchDir dir;
  auto s = read_config(broken(dir, [](RawConfig&) {}));
  EXPECT_EQ(s.size(), 3u);
  EXPECT_EQ(s.y[2], 2.5);
}

TEST(H5Errors, MissingFileNamesThePath) {
  ScratchDir dir;
  expect_read_error(dir.file("nope.h5"), {"nope.h5"});
}

TEST(H5Errors, GarbageFileIsNotHdf5) {
  ScratchDir dir;
  std::ofstream(dir.file("junk.h5")) << "this is not an HDF5 file, only some text\n";
  expect_read_error(dir.file("junk.h5"), {"junk.h5", "not an HDF5 file"});
}

TEST(H5Errors, TruncatedFileIsRejected) {
  ScratchDir dir;
  write_result(dir.file("r.h5"), testing::five_disks(), {}, {}, "{}", 0.0);
  std::string bytes = testing::slurp(dir.file("r.h5"));
  std::ofstream(dir.file("cut.h5"), std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  expect_read_error(dir.file("cut.h5"), {"cut.h5"});
}

TEST(H5Errors, MissingConfigGroup) {
  ScratchDir dir;
  { File f = File::create(dir.file("empty.h5")); }
  expect_read_error(dir.file("empty.h5"), {"empty.h5", "missing group", "/config"});
}

TEST(H5Errors, MissingDatasetIsNamed) {
  ScratchDir dir;
  expect_read_error(broken(dir, [](RawConfig& c) { c.write_velocity = false; }),
                    {"missing dataset", "/config/velocity"});
}

TEST(H5Errors, WrongShapeIsNamed) {
  ScratchDir dir;
  expect_read_error(broken(dir,
                           [](RawConfig& c) {
                             c.position_dims = {2, 3};
                           }),
                    {"/config/position", "shape (3,2)", "found (2,3)"});
  expect_read_error(broken(dir, [](RawConfig& c) { c.position_dims = {6}; }),
                    {"/config/position", "rank 2"});
  expect_read_error(broken(dir,
                           [](RawConfig& c) {
                             c.diameter = {1, 1};
                           }),
                    {"/config/diameter", "shape (3)", "found (2)"});
}

TEST(H5Errors, WrongElementTypeIsNamed) {
  ScratchDir dir;
  const std::string path = dir.file("int.h5");
  {
    File f = File::create(path);
    Group g = f.create_group("config");
    g.set_attr("N", int64_t(2));
    g.set_attr("L", 3.0);
    g.set_attr("strain", 0.0);
    g.set_attr("time", 0.0);
    g.write_i64("position", {0, 0, 1, 1}, {2, 2});
  }
  expect_read_error(path, {"/config/position", "floating-point"});
}

TEST(H5Errors, NAttributeMustBeAnIntegerOfAtLeastTwo) {
  ScratchDir dir;
  expect_read_error(broken(dir, [](RawConfig& c) { c.N = 1; }), {"/config@N", ">= 2"});
  const std::string path = dir.file("nfloat.h5");
  {
    File f = File::create(path);
    Group g = f.create_group("config");
    g.set_attr("N", 3.0);
  }
  expect_read_error(path, {"/config@N", "integer"});
}

TEST(H5Errors, NonFiniteValuesAreRejected) {
  ScratchDir dir;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expect_read_error(broken(dir, [&](RawConfig& c) { c.velocity[3] = nan; }),
                    {"/config/velocity row 1", "non-finite"});
  expect_read_error(broken(dir, [&](RawConfig& c) { c.omega[2] = INFINITY; }),
                    {"/config/omega row 2", "non-finite"});
  expect_read_error(broken(dir, [&](RawConfig& c) { c.L = nan; }), {"/config@L", "finite"});
}

TEST(H5Errors, PositionOutsideTheBoxIsRejectedNotWrapped) {
  ScratchDir dir;
  expect_read_error(broken(dir, [](RawConfig& c) { c.position[4] = 3.0; }),
                    {"/config/position row 2", "outside [0, L)"});
  expect_read_error(broken(dir, [](RawConfig& c) { c.position[1] = -1e-15; }),
                    {"/config/position row 0", "outside [0, L)"});
}

TEST(H5Errors, NonPositiveDiameterIsRejected) {
  ScratchDir dir;
  expect_read_error(broken(dir, [](RawConfig& c) { c.diameter[1] = 0.0; }),
                    {"/config/diameter row 1", "> 0"});
}

TEST(H5Errors, ContactPairsMustBeOrderedInRangeAndUnique) {
  ScratchDir dir;
  expect_read_error(broken(dir,
                           [](RawConfig& c) {
                             c.pair = {1, 0};
                             c.ut = {0.1};
                           }),
                    {"/config/contact_pair row 0", "0 <= i < j < N"});
  expect_read_error(broken(dir,
                           [](RawConfig& c) {
                             c.pair = {0, 1, 1, 3};
                             c.ut = {0.1, 0.2};
                           }),
                    {"/config/contact_pair row 1", "(1,3)"});
  expect_read_error(broken(dir,
                           [](RawConfig& c) {
                             c.pair = {0, 1, 0, 1};
                             c.ut = {0.1, 0.2};
                           }),
                    {"/config/contact_pair row 1", "repeats"});
  expect_read_error(broken(dir,
                           [](RawConfig& c) {
                             c.pair = {0, 1, 1, 2};
                             c.ut = {0.1};
                           }),
                    {"/config/contact_ut", "shape (2)"});
  expect_read_error(broken(dir,
                           [](RawConfig& c) {
                             c.pair = {0, 1};
                           }),
                    {"contact_pair and contact_ut"});
}

TEST(H5Errors, SeriesColumnsMustHaveEqualLength) {
  ScratchDir dir;
  const std::string path = dir.file("s.h5");
  write_result(path, testing::five_disks(), std::vector<dem::SeriesRow>(4), {}, "{}", 0.0);
  {
    // Rebuild the file with one short column.
    File f = File::create(dir.file("s2.h5"));
    Group g = f.create_group("series");
    for (const char* c : {"strain", "time", "S", "P", "S_kin", "P_kin", "kinetic_energy"})
      g.write_f64(c, std::vector<double>(4, 0.0), {4});
    g.write_f64("z", std::vector<double>(3, 0.0), {3});
  }
  EXPECT_EQ(read_series(path).size(), 4u);
  try {
    read_series(dir.file("s2.h5"));
    FAIL() << "expected H5Error";
  } catch (const H5Error& e) {
    EXPECT_NE(std::string(e.what()).find("/series/z has 3 rows"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sj::h5
