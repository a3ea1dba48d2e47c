// Forces and stress against an O(N^2) reference over explicit Lees-Edwards images; the threaded
// path against the serial one, bitwise.
#include <gtest/gtest.h>

#include "common/dem/dynamics.hpp"
#include "common/dem/evaluate_forces.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;
using sj::test::brute_force;
using sj::test::random_state;

namespace {

struct Case {
  int n;
  double phi;
  double strain;
};

class ForcesVsBruteForce : public ::testing::TestWithParam<Case> {};

TEST_P(ForcesVsBruteForce, ForcesAndStressAgree) {
  const Case c = GetParam();
  ContactParams p;
  p.k_n = 1.0;
  p.eta_n = 0.7;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SystemState s = random_state(c.n, c.phi, seed, c.strain, 0.2);
    const double gdot = 0.3;
    auto rep = evaluate_forces(s, p, gdot);
    ASSERT_TRUE(rep.ok()) << rep.error().to_string();
    auto ref = brute_force(s, p, gdot);
    ASSERT_GT(ref.contacts, 0);
    double fscale = 0;
    for (int i = 0; i < c.n; ++i) fscale = std::max(fscale, std::abs(ref.fx[i]) + std::abs(ref.fy[i]));
    for (int i = 0; i < c.n; ++i) {
      ASSERT_NEAR(rep.value().fx[i], ref.fx[i], 1e-12 * fscale) << "disk " << i;
      ASSERT_NEAR(rep.value().fy[i], ref.fy[i], 1e-12 * fscale) << "disk " << i;
    }
    const double sscale = std::abs(ref.sxx) + std::abs(ref.syy);
    EXPECT_NEAR(rep.value().sxx, ref.sxx, 1e-12 * sscale);
    EXPECT_NEAR(rep.value().sxy, ref.sxy, 1e-12 * sscale);
    EXPECT_NEAR(rep.value().syx, ref.syx, 1e-12 * sscale);
    EXPECT_NEAR(rep.value().syy, ref.syy, 1e-12 * sscale);
    EXPECT_NEAR(rep.value().S, -ref.sxy, 1e-12 * sscale);
    EXPECT_DOUBLE_EQ(rep.value().z, 2.0 * ref.contacts / c.n);
  }
}

// N = 16 gives fewer than 4 cells (all-pairs path); 64 and 256 use the cell stencils, whose seam
// rows depend on the strain (0.37, 12.9: offsets that are not multiples of a cell width).
INSTANTIATE_TEST_SUITE_P(Boxes, ForcesVsBruteForce,
                         ::testing::Values(Case{16, 0.8, 0.0}, Case{16, 0.85, 0.37}, Case{16, 0.9, 12.9},
                                           Case{64, 0.84, 0.37}, Case{64, 0.84, 12.9},
                                           Case{256, 0.86, 0.0}, Case{256, 0.86, 0.37},
                                           Case{256, 0.86, 12.9}));

TEST(Forces, NewtonsThirdLawTotalForceVanishes) {
  SystemState s = random_state(256, 0.88, 9, 12.9, 0.3);
  auto rep = evaluate_forces(s, ContactParams{}, 0.1).value();
  double sx = 0, sy = 0, scale = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    sx += rep.fx[i];
    sy += rep.fy[i];
    scale += std::abs(rep.fx[i]);
  }
  EXPECT_LT(std::abs(sx), 1e-13 * scale);
  EXPECT_LT(std::abs(sy), 1e-13 * scale);
}

TEST(Forces, ThreadedPathIsBitwiseTheSerialPath) {
  SystemState s = random_state(1200, 0.86, 5, 0.37, 0.2);
  Dynamics serial, threaded;
  ASSERT_TRUE(load_dynamics(serial, s, ContactParams{}, 0.2, 0.05, 1, 0.2).ok());
  ASSERT_TRUE(load_dynamics(threaded, s, ContactParams{}, 0.2, 0.05, 2, 0.2).ok());
  StepSample a, b;
  refresh_forces(serial, &a);
  refresh_forces(threaded, &b);
  EXPECT_EQ(serial.f.fx, threaded.f.fx);
  EXPECT_EQ(serial.f.fy, threaded.f.fy);
  EXPECT_EQ(a.contacts.sxy, b.contacts.sxy);
  EXPECT_EQ(a.contacts.sxx, b.contacts.sxx);
  EXPECT_EQ(a.contacts.contacts, b.contacts.contacts);
}

TEST(Forces, TooSmallBoxIsAClearError) {
  auto s = sj::test::make_state(1.5, {0.1, 0.9}, {0.5, 0.5}, {1.0, 1.0});
  auto rep = evaluate_forces(s, ContactParams{}, 0.0);
  ASSERT_FALSE(rep.ok());
  EXPECT_NE(rep.error().message.find("minimum image"), std::string::npos);
}

}  // namespace
