// `shearjam-worker forces`: a hand-computed two-disk contact, and agreement (bitwise) with a direct
// in-process evaluate_forces call on a sheared many-disk configuration.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "common/dem/evaluate_forces.hpp"
#include "common/h5/h5_handle.hpp"
#include "common/h5/h5_layout.hpp"
#include "tests/integration/runner_h5_util.hpp"
#include "tests/integration/runner_test_util.hpp"

namespace sj::runner_test {
namespace {

// Two unit disks overlapping by delta = 0.1 along x, at rest, in a box of side 5.
dem::SystemState two_disks() {
  dem::SystemState s;
  dem::resize_state(s, 2);
  s.L = 5.0;
  s.x = {1.0, 1.9};
  s.y = {1.0, 1.0};
  s.diameter = {1.0, 1.0};
  return s;
}

TEST(RunnerForces, TwoOverlappingDisksGiveTheHandComputedForceAndStress) {
  Scratch s;
  h5::write_result(s.file("two.h5"), two_disks(), {}, {}, "{}", 0.0);
  auto r = s.worker("forces " + quote(s.file("two.h5")) + " --out " + quote(s.file("f.h5")) +
                    " --contact '{\"k_n\": 2}'");
  ASSERT_EQ(r.status, 0) << r.err;
  h5::File f = h5::File::open_read(s.file("f.h5"));
  h5::Group g = f.open_group("forces");
  // r_01 = r_0 - r_1 = (-0.9, 0), n = (-1, 0); f_n = k_n delta = 0.2 pushes disk 0 to -x.
  auto force = g.read_f64("force", 2);
  ASSERT_EQ(force.dims, (std::vector<uint64_t>{2, 2}));
  EXPECT_NEAR(force.data[0], -0.2, 1e-14);
  EXPECT_NEAR(force.data[1], 0.0, 1e-14);
  EXPECT_NEAR(force.data[2], 0.2, 1e-14);
  EXPECT_NEAR(force.data[3], 0.0, 1e-14);
  // P = r_ij . f_ij / (2 L^2) = 0.9 * 0.2 / 50; S = -x_ij f_ij,y / L^2 = 0.
  EXPECT_NEAR(g.attr_f64("P"), 0.9 * 0.2 / 50.0, 1e-15);
  EXPECT_NEAR(g.attr_f64("S"), 0.0, 1e-15);
  EXPECT_NEAR(g.attr_f64("sxx"), 0.9 * 0.2 / 25.0, 1e-15);
  EXPECT_EQ(g.attr_f64("z"), 1.0);
  EXPECT_EQ(g.read_f64("torque", 1).data, (std::vector<double>{0.0, 0.0}));
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["P"].get<double>(), g.attr_f64("P"));
}

TEST(RunnerForces, OutputEqualsADirectEvaluateForcesCall) {
  Scratch s;
  write_text(s.file("job.json"), tiny_sllod_job(5));
  ASSERT_EQ(s.worker("run " + quote(s.file("job.json")) + " --out " + quote(s.file("r.h5"))).status,
            0);
  auto r = s.worker("forces " + quote(s.file("r.h5")) + " --out " + quote(s.file("f.h5")) +
                    " --gamma-dot 1e-3 --contact '{\"k_n\": 1.5, \"eta_n\": 0.5}'");
  ASSERT_EQ(r.status, 0) << r.err;

  const auto state = h5::read_config(s.file("r.h5"));
  dem::ContactParams p;
  p.k_n = 1.5;
  p.eta_n = 0.5;
  auto direct = dem::evaluate_forces(state, p, 1e-3);
  ASSERT_TRUE(direct.ok()) << direct.error().to_string();
  const auto& d = direct.value();
  ASSERT_GT(d.z, 0.0) << "the test needs contacts to mean anything";

  h5::File f = h5::File::open_read(s.file("f.h5"));
  h5::Group g = f.open_group("forces");
  auto force = g.read_f64("force", 2);
  ASSERT_EQ(force.dims, (std::vector<uint64_t>{state.size(), 2}));
  for (size_t i = 0; i < state.size(); ++i) {
    EXPECT_EQ(force.data[2 * i], d.fx[i]) << "disk " << i;
    EXPECT_EQ(force.data[2 * i + 1], d.fy[i]) << "disk " << i;
  }
  EXPECT_EQ(g.read_f64("torque", 1).data, d.torque);
  EXPECT_EQ(g.attr_f64("S"), d.S);
  EXPECT_EQ(g.attr_f64("P"), d.P);
  EXPECT_EQ(g.attr_f64("sxx"), d.sxx);
  EXPECT_EQ(g.attr_f64("sxy"), d.sxy);
  EXPECT_EQ(g.attr_f64("syx"), d.syx);
  EXPECT_EQ(g.attr_f64("syy"), d.syy);
  EXPECT_EQ(g.attr_f64("z"), d.z);
  // /config is the input, unchanged.
  auto in = flatten_h5(s.file("r.h5")), out = flatten_h5(s.file("f.h5"));
  for (const char* k :
       {"/config/position", "/config/velocity", "/config/diameter", "/config@L", "/config@strain"})
    EXPECT_TRUE(in[k] == out[k]) << k;
  // The dashpot sees the shear rate: another gamma_dot gives another stress.
  auto other = dem::evaluate_forces(state, p, 0.0);
  ASSERT_TRUE(other.ok());
  EXPECT_NE(other.value().S, d.S);
}

TEST(RunnerForces, FrictionAtRestGivesNoTorque) {
  // Two disks at rest with no stored history: v_t = 0 and u_t = 0, so f_t = 0 and no torque,
  // while the normal force is as without friction.
  Scratch s;
  h5::write_result(s.file("two.h5"), two_disks(), {}, {}, "{}", 0.0);
  auto r = s.worker("forces " + quote(s.file("two.h5")) + " --out " + quote(s.file("f.h5")) +
                    " --mu 0.5");
  ASSERT_EQ(r.status, 0) << r.err;
  h5::File f = h5::File::open_read(s.file("f.h5"));
  h5::Group g = f.open_group("forces");
  EXPECT_EQ(g.read_f64("torque", 1).data, (std::vector<double>{0.0, 0.0}));
  EXPECT_NEAR(g.read_f64("force", 2).data[0], -0.1, 1e-14);
}

}  // namespace
}  // namespace sj::runner_test
