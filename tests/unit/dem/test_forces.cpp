// Forces and stress against an O(N^2) reference over explicit Lees-Edwards images; the threaded
// path against the serial one, bitwise.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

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
    for (int i = 0; i < c.n; ++i)
      fscale = std::max(fscale, std::abs(ref.fx[i]) + std::abs(ref.fy[i]));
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
                         ::testing::Values(Case{16, 0.8, 0.0}, Case{16, 0.85, 0.37},
                                           Case{16, 0.9, 12.9}, Case{64, 0.84, 0.37},
                                           Case{64, 0.84, 12.9}, Case{256, 0.86, 0.0},
                                           Case{256, 0.86, 0.37}, Case{256, 0.86, 12.9}));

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

// The largest overlap a sampled step reports, against all pairs in the storage order: the first
// pair (rows ascending, partners ascending) of the largest delta / sigma_ij, computed with the
// kernel's own expressions so the ratio must agree bit for bit; and the contact count.
struct LargestOverlap {
  double ratio = 0;
  int64_t i = -1, j = -1, contacts = 0;
};

LargestOverlap largest_overlap_brute_force(const Dynamics& d) {
  LargestOverlap out;
  const int64_t n = int64_t(d.s.size());
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t j = i + 1; j < n; ++j) {
      double dx = d.s.x[i] - d.s.x[j], dy = d.s.y[i] - d.s.y[j];
      d.box.minimum_image(dx, dy);
      const double s = 0.5 * (d.s.diameter[i] + d.s.diameter[j]);
      const double r2 = dx * dx + dy * dy;
      if (r2 >= s * s) continue;
      ++out.contacts;
      const double ratio = (s - std::sqrt(r2)) / s;
      if (ratio > out.ratio) out = {ratio, i, j, out.contacts};
    }
  }
  return out;
}

void expect_largest_overlap(const SystemState& s, int parts, int64_t pair_loop_rows,
                            const std::string& what) {
  Dynamics d;
  d.ws.pair_loop_rows = pair_loop_rows;
  ASSERT_TRUE(load_dynamics(d, s, ContactParams{}, 0.2, 0.05, parts, 0.2).ok());
  StepSample sample;
  ASSERT_TRUE(refresh_forces(d, &sample).ok());
  const LargestOverlap ref = largest_overlap_brute_force(d);
  ASSERT_GT(ref.contacts, 0);
  const ContactSums& c = sample.contacts;
  EXPECT_EQ(c.contacts, ref.contacts) << what;
  EXPECT_EQ(c.max_overlap_ratio, ref.ratio) << what;
  EXPECT_EQ(c.max_overlap_i, ref.i) << what;
  EXPECT_EQ(c.max_overlap_j, ref.j) << what;
}

TEST(Forces, LargestOverlapIsTheFirstLargestPairForAnyPartsAndLoopForm) {
  for (uint64_t seed : {3, 4}) {
    const SystemState s = random_state(1500, 0.87, seed, 0.37, 0.2);
    for (int parts : {1, 3})
      for (int64_t rows : {int64_t(0), kPairLoopRows})
        expect_largest_overlap(s, parts, rows,
                               "random, seed " + std::to_string(seed) + ", " +
                                   std::to_string(parts) + " parts, pair loop from " +
                                   std::to_string(rows));
  }
  // A square lattice whose spacing and box are exact binary fractions: every touching pair has
  // the same ratio to the last bit, so only the "first largest" rule decides, across blocks and
  // row chunks (1024 disks: 16 blocks, 4 chunks).
  const int side = 32;
  const double a = 0.9375;
  std::vector<double> x, y, dia;
  for (int r = 0; r < side; ++r)
    for (int c = 0; c < side; ++c) {
      x.push_back((c + 0.5) * a);
      y.push_back((r + 0.5) * a);
      dia.push_back(1.0);
    }
  const SystemState lattice = sj::test::make_state(side * a, x, y, dia);
  for (int parts : {1, 3})
    for (int64_t rows : {int64_t(0), kPairLoopRows})
      expect_largest_overlap(
          lattice, parts, rows,
          "lattice, " + std::to_string(parts) + " parts, pair loop from " + std::to_string(rows));
}

// sigma_ij kept per near pair (up to kListedSigmaMaxDisks disks) or computed from the diameters
// in the gather: the same bits, for both contact laws, any part count and both loop forms. The
// list's value is the pair's own (d_i + d_j) / 2; a frictionless list keeps no outer slots.
TEST(Forces, ListedSigmaIsThePairsOwnAndChangesNoBit) {
  for (double mu : {0.0, 0.4}) {
    ContactParams p;
    p.mu = mu;
    const SystemState s = sj::test::frictional_state(1500, 0.87, 6, 0.37);
    for (int parts : {1, 2})
      for (int64_t rows : {int64_t(0), kPairLoopRows}) {
        const std::string what = "mu " + std::to_string(mu) + ", " + std::to_string(parts) +
                                 " parts, pair loop from " + std::to_string(rows);
        Dynamics d;
        d.ws.pair_loop_rows = rows;
        ASSERT_TRUE(load_dynamics(d, s, p, 0.2, 0.02, parts, 0.2).ok());
        for (int k = 0; k < 30; ++k) ASSERT_TRUE(sllod_step(d, nullptr));
        const NeighborList& l = d.list;
        ASSERT_EQ(l.near_sigma.size(), l.near_pairs()) << what;
        for (size_t q = 0; q < l.near_pairs(); ++q)
          ASSERT_EQ(l.near_sigma[q],
                    0.5 * (d.s.diameter[l.near_row[q]] + d.s.diameter[l.near_partner[q]]))
              << what << ", pair " << q;
        EXPECT_EQ(l.near_slot.size(), mu > 0 ? l.near_pairs() : 0) << what;
        Dynamics gathered = d;
        gathered.list.near_sigma.clear();
        StepSample a, b;
        ASSERT_TRUE(refresh_forces(d, &a).ok());
        ASSERT_TRUE(refresh_forces(gathered, &b).ok());
        EXPECT_EQ(d.f.fx, gathered.f.fx) << what;
        EXPECT_EQ(d.f.fy, gathered.f.fy) << what;
        EXPECT_EQ(d.f.torque, gathered.f.torque) << what;
        EXPECT_EQ(d.vt, gathered.vt) << what;
        EXPECT_EQ(a.contacts.sxy, b.contacts.sxy) << what;
        EXPECT_EQ(a.contacts.syy, b.contacts.syy) << what;
        EXPECT_EQ(a.contacts.max_overlap_ratio, b.contacts.max_overlap_ratio) << what;
        EXPECT_EQ(a.contacts.max_overlap_i, b.contacts.max_overlap_i) << what;
      }
  }
}

// Beyond kListedSigmaMaxDisks the list keeps no sigma (its memory, neighbor_list.hpp); at the
// limit it does.
TEST(Forces, ListedSigmaStopsAtItsSystemSize) {
  for (int64_t n : {kListedSigmaMaxDisks, kListedSigmaMaxDisks + 1}) {
    // Disks of diameter 1 on a square lattice of spacing 1.05 (near, not touching), rows of 512.
    const int64_t side = 512, rows = (n + side - 1) / side;
    const double a = 1.05, L = a * double(rows > side ? rows : side);
    std::vector<double> x(n), y(n), dia(n, 1.0);
    for (int64_t k = 0; k < n; ++k) {
      x[k] = (double(k % side) + 0.5) * a;
      y[k] = (double(k / side) + 0.5) * a;
    }
    NeighborList list;
    list.skin = 0.3;
    ASSERT_TRUE(
        build_neighbor_list(x.data(), y.data(), dia.data(), n, LeesEdwardsBox(L, 0.0), 0.0, list)
            .ok());
    ASSERT_GT(list.near_pairs(), 0u) << n;
    EXPECT_EQ(list.near_sigma.size(), n <= kListedSigmaMaxDisks ? list.near_pairs() : 0) << n;
  }
}

TEST(Forces, TooSmallBoxIsAClearError) {
  auto s = sj::test::make_state(1.5, {0.1, 0.9}, {0.5, 0.5}, {1.0, 1.0});
  auto rep = evaluate_forces(s, ContactParams{}, 0.0);
  ASSERT_FALSE(rep.ok());
  EXPECT_NE(rep.error().message.find("minimum image"), std::string::npos);
}

}  // namespace
