// The Verlet list holds every pair within reach (compared with all pairs), at any strain, and the
// displacement criterion keeps it complete while the system shears.
#include "common/dem/neighbor_list.hpp"

#include <gtest/gtest.h>

#include <set>

#include "common/dem/dynamics.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;

namespace {

std::set<std::pair<int64_t, int64_t>> listed_ids(const Dynamics& d) {
  std::set<std::pair<int64_t, int64_t>> out;
  for (size_t i = 0; i + 1 < d.list.row_start.size(); ++i)
    for (int32_t k = d.list.row_start[i]; k < d.list.row_start[i + 1]; ++k) {
      int64_t a = d.id[i], b = d.id[d.list.partner[k]];
      out.insert({std::min(a, b), std::max(a, b)});
    }
  return out;
}

// Pairs in contact now, by brute force over explicit images.
std::set<std::pair<int64_t, int64_t>> contacts(const SystemState& s) {
  std::set<std::pair<int64_t, int64_t>> out;
  const double off = (s.strain - std::floor(s.strain)) * s.L;
  for (size_t i = 0; i < s.size(); ++i)
    for (size_t j = i + 1; j < s.size(); ++j)
      for (int ny = -1; ny <= 1; ++ny)
        for (int nx = -2; nx <= 2; ++nx) {
          const double dx = s.x[i] - (s.x[j] + nx * s.L + ny * off), dy = s.y[i] - (s.y[j] + ny * s.L);
          if (std::hypot(dx, dy) < 0.5 * (s.diameter[i] + s.diameter[j])) out.insert({int64_t(i), int64_t(j)});
        }
  return out;
}

TEST(NeighborList, RowsAreSortedAndHalf) {
  auto s = sj::test::random_state(400, 0.84, 2, 12.9, 0.0);
  Dynamics d;
  ASSERT_TRUE(load_dynamics(d, s, ContactParams{}, 0.0, 0.05, 1, 0.2).ok());
  EXPECT_FALSE(d.list.brute_force);
  for (size_t i = 0; i + 1 < d.list.row_start.size(); ++i)
    for (int32_t k = d.list.row_start[i]; k < d.list.row_start[i + 1]; ++k) {
      EXPECT_GT(d.list.partner[k], int32_t(i));
      if (k > d.list.row_start[i]) {
        EXPECT_GT(d.list.partner[k], d.list.partner[k - 1]);
      }
    }
}

TEST(NeighborList, StaysCompleteUnderFastShear) {
  // A high rate and a long run: many seam crossings, offset wrapping past L, several rebuilds.
  auto s = sj::test::random_state(96, 0.82, 4, 0.37, 0.05);
  Dynamics d;
  ASSERT_TRUE(load_dynamics(d, s, ContactParams{}, 0.05, 0.05, 1, 0.2).ok());
  for (int step = 0; step < 1500; ++step) {
    ASSERT_TRUE(sllod_step(d, nullptr)) << d.failure;
    if (step % 25 != 0) continue;
    const SystemState now = export_state(d);
    const auto listed = listed_ids(d);
    for (const auto& pr : contacts(now)) {
      ASSERT_TRUE(listed.count(pr)) << "contact " << pr.first << "-" << pr.second << " missing at step " << step;
    }
  }
  EXPECT_GT(d.list.builds, 2);
  EXPECT_GT(d.s.strain, 1.5);  // the offset went past L at least once
}

}  // namespace
