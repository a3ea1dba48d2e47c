// z_nr, the contact number without rattlers (issue 9 item 6): against an independent brute-force
// removal on hand-built and random packings, a chain of rattlers removed one after another, the
// isostatic bound of a jammed frictionless QS state, and zero far below jamming.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <utility>
#include <vector>

#include "common/dem/dynamics.hpp"
#include "common/dem/prepare.hpp"
#include "common/dem/rattlers.hpp"
#include "common/dem/run.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;

namespace {

// Brute force: pairs of disks at rest that overlap over the explicit images of a periodic box
// (no shear offset), then sweeps that drop every disk with fewer than 3 remaining contacts until a
// sweep drops none.
struct Reference {
  double z_nr = 0;
  int64_t remaining = 0;
};
Reference reference_z_nr(const SystemState& s) {
  const int n = int(s.size());
  std::set<std::pair<int, int>> pairs;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int ix = -1; ix <= 1; ++ix)
        for (int iy = -1; iy <= 1; ++iy) {
          const double dx = s.x[i] - s.x[j] - ix * s.L, dy = s.y[i] - s.y[j] - iy * s.L;
          const double sij = 0.5 * (s.diameter[i] + s.diameter[j]);
          if (dx * dx + dy * dy < sij * sij) pairs.insert({i, j});
        }
  std::vector<bool> gone(n, false);
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<int> degree(n, 0);
    for (auto [i, j] : pairs)
      if (!gone[i] && !gone[j]) ++degree[i], ++degree[j];
    for (int i = 0; i < n; ++i)
      if (!gone[i] && degree[i] < 3) gone[i] = changed = true;
  }
  Reference r;
  int64_t contacts = 0;
  for (auto [i, j] : pairs) contacts += !gone[i] && !gone[j];
  for (int i = 0; i < n; ++i) r.remaining += !gone[i];
  if (r.remaining > 0) r.z_nr = 2.0 * double(contacts) / double(r.remaining);
  return r;
}

RattlerFreeContacts engine_z_nr(const SystemState& s, int threads = 1) {
  Dynamics d;
  EXPECT_TRUE(load_dynamics(d, s, ContactParams{}, 0.0, 0.05, threads, 0.2).ok());
  return rattler_free_contacts(d);
}

// A hexagon of six unit disks around a seventh, spacing 0.98 (each ring disk touches the centre
// and its two ring neighbours: 3 contacts; the centre 6), in a box of side 10.
std::vector<std::pair<double, double>> hexagon() {
  std::vector<std::pair<double, double>> p = {{5.0, 5.0}};
  for (int k = 0; k < 6; ++k)
    p.push_back({5.0 + 0.98 * std::cos(k * M_PI / 3), 5.0 + 0.98 * std::sin(k * M_PI / 3)});
  return p;
}

SystemState state_of(const std::vector<std::pair<double, double>>& p) {
  std::vector<double> x, y;
  for (auto [a, b] : p) {
    x.push_back(a);
    y.push_back(b);
  }
  return sj::test::make_state(10.0, x, y, std::vector<double>(p.size(), 1.0));
}

TEST(Rattlers, ARigidHexagonKeepsEveryDisk) {
  const auto s = state_of(hexagon());
  const auto z = engine_z_nr(s);
  EXPECT_EQ(z.remaining, 7);
  EXPECT_DOUBLE_EQ(z.z_nr, 24.0 / 7.0);  // 12 contacts among 7 disks
  EXPECT_DOUBLE_EQ(reference_z_nr(s).z_nr, z.z_nr);
}

TEST(Rattlers, ADiskWithTwoContactsIsARattler) {
  // A disk in the nook outside ring disks 1 and 2 touches only them.
  auto p = hexagon();
  const double r = 0.98 * std::sqrt(3.0), a = M_PI / 2;  // between ring disks at 60 and 120 deg
  p.push_back({5.0 + r * std::cos(a), 5.0 + r * std::sin(a)});
  const auto s = state_of(p);
  const auto z = engine_z_nr(s);
  EXPECT_EQ(z.remaining, 7);
  EXPECT_DOUBLE_EQ(z.z_nr, 24.0 / 7.0);
  EXPECT_DOUBLE_EQ(reference_z_nr(s).z_nr, z.z_nr);
}

TEST(Rattlers, RemovingARattlerCanMakeItsNeighbourOne) {
  // A chain: the nook disk C now also touches a disk D further out, so C has 3 contacts, D one.
  // D goes first, which leaves C with 2: C goes too, and the hexagon remains.
  auto p = hexagon();
  const double r = 0.98 * std::sqrt(3.0), a = M_PI / 2;
  p.push_back({5.0 + r * std::cos(a), 5.0 + r * std::sin(a)});
  p.push_back({5.0 + (r + 0.98) * std::cos(a), 5.0 + (r + 0.98) * std::sin(a)});
  const auto s = state_of(p);
  const auto z = engine_z_nr(s);
  EXPECT_EQ(z.remaining, 7);
  EXPECT_DOUBLE_EQ(z.z_nr, 24.0 / 7.0);
  const auto ref = reference_z_nr(s);
  EXPECT_EQ(ref.remaining, 7);
  EXPECT_DOUBLE_EQ(ref.z_nr, z.z_nr);
}

TEST(Rattlers, AgreesWithTheBruteForceOnRandomOverlappingPackings) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    for (double phi : {0.7, 0.85, 1.0}) {
      const auto s = sj::test::random_state(40, phi, seed, 0.0, 0.0);
      const auto z = engine_z_nr(s);
      const auto ref = reference_z_nr(s);
      EXPECT_EQ(z.remaining, ref.remaining) << seed << " " << phi;
      EXPECT_DOUBLE_EQ(z.z_nr, ref.z_nr) << seed << " " << phi;
    }
  }
}

TEST(Rattlers, TheSameOnEveryThreadCount) {
  // 1200 disks: several stress chunks, so 2 and 3 threads own real ranges of rows.
  for (double phi : {0.84, 1.0}) {
    const auto s = sj::test::random_state(1200, phi, 7, 0.0, 0.0);
    const auto ref = reference_z_nr(s);
    ASSERT_GT(ref.remaining, 0) << phi;
    for (int threads : {1, 2, 3}) {
      const auto z = engine_z_nr(s, threads);
      EXPECT_EQ(z.remaining, ref.remaining) << phi << " " << threads;
      EXPECT_DOUBLE_EQ(z.z_nr, ref.z_nr) << phi << " " << threads;
    }
  }
}

TEST(Rattlers, CountsAContactThatTheNearListHasNotSeenYet) {
  // Ring disk 1 starts 1.07 from the centre: in the outer list (reach 1.2) but not in the near
  // list (reach 1.05). Moved back to 0.98 with its drift declared, as a step would, the near list
  // is due for a prune and the outer list is not due for a rebuild: the analysis must still see
  // the disk's three contacts.
  auto p = hexagon();
  p[1] = {5.0 + 1.07, 5.0};
  Dynamics d;
  ASSERT_TRUE(load_dynamics(d, state_of(p), ContactParams{}, 0.0, 0.05, 1, 0.2).ok());
  const auto before = rattler_free_contacts(d);
  EXPECT_LT(before.remaining, 7);  // disk 1 had no contact: the ring comes apart
  int64_t k = -1;
  for (size_t i = 0; i < d.id.size(); ++i)
    if (d.id[i] == 1) k = int64_t(i);
  ASSERT_GE(k, 0);
  d.s.x[k] = 5.0 + 0.98;
  d.s.y[k] = 5.0;
  d.list.add_drift(0.09);
  ASSERT_TRUE(needs_prune(d.list, d.s.strain));
  ASSERT_FALSE(needs_rebuild(d.list, d.s.strain));
  const auto after = rattler_free_contacts(d);
  EXPECT_EQ(after.remaining, 7);
  EXPECT_DOUBLE_EQ(after.z_nr, 24.0 / 7.0);
}

TEST(Rattlers, JammedFrictionlessQuasiStaticStateIsAtLeastIsostatic) {
  RunConfig c;
  c.method = Method::kQuasiStatic;
  c.N = 64;
  c.phi = 0.9;
  c.seed = 11;
  c.qs.dgamma = 1e-3;
  c.strain_transient = 0.0;
  c.strain_measure = 0.008;  // eight relaxed states
  c.series_blocks = 4;
  const auto out = run_simulation(c);
  ASSERT_EQ(out.status, RunOutcome::Status::kDone) << out.error;
  std::printf("QS phi 0.9: S %.4g z %.3f z_nr %.3f jammed %.2f\n", out.summary.S.mean,
              out.summary.z.mean, out.summary.z_nr.mean, *out.summary.jammed_fraction);
  ASSERT_GT(out.summary.P.mean, 1e-3);  // jammed: a pressure-bearing network
  // Isostatic counting for N' disks in a periodic box: N' z_nr / 2 >= 2 (N' - 1).
  const auto z = engine_z_nr(out.final_state);
  ASSERT_GT(z.remaining, 0);
  EXPECT_GE(z.z_nr, 4.0 * (1.0 - 1.0 / double(z.remaining)));
  EXPECT_GE(out.summary.z_nr.mean, 4.0 * (1.0 - 1.0 / double(z.remaining)));
  EXPECT_LE(out.summary.z_nr.mean, 6.0);
}

TEST(Rattlers, FarBelowJammingNothingBearsLoad) {
  auto prepared = prepared_configuration(64, 0.5, 3, ContactParams{}, 1);
  ASSERT_TRUE(prepared.ok());
  const auto z = engine_z_nr(prepared.value().state);
  EXPECT_EQ(z.remaining, 0);
  EXPECT_EQ(z.z_nr, 0.0);
}

}  // namespace
