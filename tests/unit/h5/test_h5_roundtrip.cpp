// Round trips of the HDF5 layout: /config (with contact history), /series, /result attributes,
// checkpoints and /forces come back exactly as written.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/h5/h5_handle.hpp"
#include "common/h5/h5_layout.hpp"
#include "tests/unit/h5/h5_test_util.hpp"

namespace sj::h5 {
namespace {

using testing::five_disks;
using testing::ScratchDir;

std::vector<dem::SeriesRow> three_rows() {
  std::vector<dem::SeriesRow> rows(3);
  for (int r = 0; r < 3; ++r) {
    double b = r + 1;
    rows[r] = {0.1 * b, 10 * b, 1e-3 * b, 2e-2 * b, -1e-6 * b, 3e-6 * b, 0.5 * b, 3.0 + 0.1 * b, 7e-4 * b};
  }
  return rows;
}

dem::RunSummary summary(bool qs) {
  dem::RunSummary s;
  s.S = {1.5e-3, 2e-5, 50, true};
  s.P = {2.5e-2, 3e-4, 50, false};
  s.S_kin = {-1e-7, 1e-8, 50, true};
  s.P_kin = {4e-6, 5e-7, 50, true};
  s.z = {3.9, 0.01, 50, true};
  if (qs) {
    s.jammed_fraction = 0.625;
    s.jammed_samples = 16;
  }
  s.steps = 123456;
  s.wall_seconds = 1.25;
  return s;
}

TEST(H5Config, RoundTripKeepsEveryValueAndTheContactHistory) {
  ScratchDir dir;
  const auto s = five_disks();
  write_result(dir.file("r.h5"), s, three_rows(), summary(false), "{\"phi\":0.8}", 0.5);
  testing::expect_same_state(s, read_config(dir.file("r.h5")));
}

TEST(H5Config, FrictionlessStateHasNoContactDatasets) {
  ScratchDir dir;
  auto s = five_disks();
  s.contacts.clear();
  write_result(dir.file("r.h5"), s, {}, summary(false), "{}", 0.0);
  File f = File::open_read(dir.file("r.h5"));
  Group g = f.open_group("config");
  EXPECT_FALSE(g.has("contact_pair"));
  EXPECT_FALSE(g.has("contact_ut"));
  EXPECT_TRUE(read_config(dir.file("r.h5")).contacts.empty());
}

TEST(H5Config, LayoutHasTheSpecifiedShapesAndTypes) {
  ScratchDir dir;
  write_result(dir.file("r.h5"), five_disks(), three_rows(), summary(false), "{}", 0.5);
  File f = File::open_read(dir.file("r.h5"));
  Group g = f.open_group("config");
  EXPECT_EQ(g.attr_class("N"), ValueClass::kInteger);
  EXPECT_EQ(g.attr_i64("N"), 5);
  EXPECT_EQ(g.attr_class("L"), ValueClass::kFloat);
  EXPECT_EQ(g.dataset_dims("position"), (std::vector<uint64_t>{5, 2}));
  EXPECT_EQ(g.dataset_dims("velocity"), (std::vector<uint64_t>{5, 2}));
  EXPECT_EQ(g.dataset_dims("omega"), (std::vector<uint64_t>{5}));
  EXPECT_EQ(g.dataset_dims("diameter"), (std::vector<uint64_t>{5}));
  EXPECT_EQ(g.dataset_class("contact_pair"), ValueClass::kInteger);
  EXPECT_EQ(g.dataset_dims("contact_pair"), (std::vector<uint64_t>{3, 2}));
  EXPECT_EQ(g.dataset_dims("contact_ut"), (std::vector<uint64_t>{3}));
  // Row-major (N,2): row i is (x_i, y_i).
  auto pos = g.read_f64("position", 2);
  EXPECT_EQ(pos.data[2], 1.1);
  EXPECT_EQ(pos.data[3], 1.6);
}

TEST(H5Series, RoundTripAndOneDatasetPerColumn) {
  ScratchDir dir;
  const auto rows = three_rows();
  write_result(dir.file("r.h5"), five_disks(), rows, summary(false), "{}", 0.5);
  auto back = read_series(dir.file("r.h5"));
  ASSERT_EQ(back.size(), rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    EXPECT_EQ(back[r].strain, rows[r].strain);
    EXPECT_EQ(back[r].time, rows[r].time);
    EXPECT_EQ(back[r].S, rows[r].S);
    EXPECT_EQ(back[r].P, rows[r].P);
    EXPECT_EQ(back[r].S_kin, rows[r].S_kin);
    EXPECT_EQ(back[r].P_kin, rows[r].P_kin);
    EXPECT_EQ(back[r].kinetic_energy, rows[r].kinetic_energy);
    EXPECT_EQ(back[r].z, rows[r].z);
    EXPECT_EQ(back[r].S_end, rows[r].S_end);
  }
  File f = File::open_read(dir.file("r.h5"));
  Group g = f.open_group("series");
  EXPECT_EQ(g.member_names(),
            (std::vector<std::string>{"P", "P_kin", "S", "S_end", "S_kin", "kinetic_energy",
                                      "relax_steps", "relax_steps_max", "residual_force", "strain",
                                      "time", "z", "z_nr"}));
  EXPECT_EQ(g.attr_i64("rows"), 3);
}

TEST(H5Series, EmptySeriesRoundTrips) {
  ScratchDir dir;
  write_result(dir.file("r.h5"), five_disks(), {}, summary(false), "{}", 0.5);
  EXPECT_TRUE(read_series(dir.file("r.h5")).empty());
}

TEST(H5Result, AttributesHoldTheSummaryAndTheJobSpec) {
  ScratchDir dir;
  const std::string spec = R"({"N":16,"method":"sllod","phi":0.84})";
  write_result(dir.file("r.h5"), five_disks(), three_rows(), summary(false), spec, 0.5);
  File f = File::open_read(dir.file("r.h5"));
  Group g = f.open_group("result");
  EXPECT_EQ(g.attr_f64("S"), 1.5e-3);
  EXPECT_EQ(g.attr_f64("S_err"), 2e-5);
  EXPECT_EQ(g.attr_i64("S_err_reliable"), 1);
  EXPECT_EQ(g.attr_i64("P_err_reliable"), 0);
  EXPECT_EQ(g.attr_f64("P"), 2.5e-2);
  EXPECT_EQ(g.attr_f64("P_err"), 3e-4);
  EXPECT_EQ(g.attr_f64("S_kin"), -1e-7);
  EXPECT_EQ(g.attr_f64("P_kin_err"), 5e-7);
  EXPECT_EQ(g.attr_f64("z"), 3.9);
  EXPECT_EQ(g.attr_i64("S_samples"), 50);
  EXPECT_EQ(g.attr_i64("steps"), 123456);
  EXPECT_EQ(g.attr_f64("wall_seconds"), 1.25);
  EXPECT_EQ(g.attr_f64("strain_transient"), 0.5);
  EXPECT_EQ(g.attr_string("job_spec"), spec);
  EXPECT_FALSE(g.attr_string("engine_version").empty());
  EXPECT_NE(g.attr_string("error_method").find("blocking"), std::string::npos);
  // SLLOD: no jammed fraction, and not a NaN placeholder either.
  EXPECT_FALSE(g.has_attr("jammed_fraction"));
  EXPECT_FALSE(g.has_attr("jammed_samples"));
}

TEST(H5Result, QuasiStaticResultCarriesTheJammedFraction) {
  ScratchDir dir;
  write_result(dir.file("r.h5"), five_disks(), three_rows(), summary(true), "{}", 0.5);
  File f = File::open_read(dir.file("r.h5"));
  Group g = f.open_group("result");
  EXPECT_EQ(g.attr_f64("jammed_fraction"), 0.625);
  EXPECT_EQ(g.attr_i64("jammed_samples"), 16);
}

TEST(H5Result, SameContentGivesTheSameBytes) {
  ScratchDir dir;
  write_result(dir.file("a.h5"), five_disks(), three_rows(), summary(true), "{}", 0.5);
  write_result(dir.file("b.h5"), five_disks(), three_rows(), summary(true), "{}", 0.5);
  EXPECT_EQ(testing::slurp(dir.file("a.h5")), testing::slurp(dir.file("b.h5")));
}

TEST(H5Result, FailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  ScratchDir dir;
  const std::string path = dir.file("r.h5");
  write_result(path, five_disks(), three_rows(), summary(false), "{\"old\":1}", 0.5);
  const std::string before = testing::slurp(path);
  auto broken = five_disks();
  broken.omega.pop_back();  // inconsistent lengths: the writer must refuse, not read past the end
  EXPECT_THROW(write_result(path, broken, three_rows(), summary(false), "{}", 0.5), H5Error);
  EXPECT_EQ(testing::slurp(path), before);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(H5Checkpoint, RoundTripRestoresStateSeriesAndResumePoint) {
  ScratchDir dir;
  const auto s = five_disks();
  const auto rows = three_rows();
  write_checkpoint(dir.file("c.h5"), s, rows, 98765, 0.25, std::nullopt, "{\"seed\":3}");
  Checkpoint c = read_checkpoint(dir.file("c.h5"));
  testing::expect_same_state(s, c.state);
  ASSERT_EQ(c.resume.series.size(), rows.size());
  EXPECT_EQ(c.resume.series[2].S, rows[2].S);
  EXPECT_EQ(c.resume.steps, 98765);
  EXPECT_EQ(c.resume.strain_origin, 0.25);
  EXPECT_EQ(c.job_spec_json, "{\"seed\":3}");
}

TEST(H5Checkpoint, ResultFileIsNotACheckpoint) {
  ScratchDir dir;
  write_result(dir.file("r.h5"), five_disks(), three_rows(), summary(false), "{}", 0.5);
  try {
    read_checkpoint(dir.file("r.h5"));
    FAIL() << "expected H5Error";
  } catch (const H5Error& e) {
    EXPECT_NE(std::string(e.what()).find("/checkpoint"), std::string::npos) << e.what();
  }
}

TEST(H5Forces, FileHoldsTheConfigAndTheForces) {
  ScratchDir dir;
  const auto s = five_disks();
  dem::ForceReport r;
  r.fx = {1, 2, 3, 4, -10};
  r.fy = {-1, -2, -3, -4, 10};
  r.torque = {0.1, 0.2, 0.3, 0.4, -1.0};
  r.sxx = 1.5;
  r.sxy = -0.25;
  r.syx = -0.125;
  r.syy = 2.5;
  r.S = 0.25;
  r.P = 2.0;
  r.z = 1.2;
  write_forces(dir.file("f.h5"), s, r);
  testing::expect_same_state(s, read_config(dir.file("f.h5")));
  File f = File::open_read(dir.file("f.h5"));
  Group g = f.open_group("forces");
  auto force = g.read_f64("force", 2);
  EXPECT_EQ(force.dims, (std::vector<uint64_t>{5, 2}));
  EXPECT_EQ(force.data, (std::vector<double>{1, -1, 2, -2, 3, -3, 4, -4, -10, 10}));
  EXPECT_EQ(g.read_f64("torque", 1).data, r.torque);
  EXPECT_EQ(g.attr_f64("S"), 0.25);
  EXPECT_EQ(g.attr_f64("P"), 2.0);
  EXPECT_EQ(g.attr_f64("sxx"), 1.5);
  EXPECT_EQ(g.attr_f64("sxy"), -0.25);
  EXPECT_EQ(g.attr_f64("syx"), -0.125);
  EXPECT_EQ(g.attr_f64("syy"), 2.5);
  EXPECT_EQ(g.attr_f64("z"), 1.2);
}

}  // namespace
}  // namespace sj::h5
