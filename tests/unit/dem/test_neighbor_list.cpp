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

std::set<std::pair<int64_t, int64_t>> near_ids(const Dynamics& d) {
  std::set<std::pair<int64_t, int64_t>> out;
  for (size_t i = 0; i + 1 < d.list.near_start.size(); ++i)
    for (int32_t q = d.list.near_start[i]; q < d.list.near_start[i + 1]; ++q) {
      int64_t a = d.id[i], b = d.id[d.list.near_partner[q]];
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

// The cell build's rows are exactly the brute-force half rows (every j > i within
// sigma_ij + skin, minimum image, ascending), row by row, in any storage order: in the cell order
// of a block start (where the stencil skips the row below a disk) and in random order (where it
// may skip nothing); on the smallest cell grid (4 across, where the seam rows' four cells are the
// whole row) and on larger ones; at offsets across the whole box, with disks on cell edges and at
// the box's edges. Listed on one part and on three (each part's rows on their own, then joined),
// with and without outer slots, with the near list and its cross pairs checked the same way.
void expect_lists_are_the_brute_force(const SystemState& s, double skin, int parts, bool slots);

void expect_rows_are_the_brute_force(SystemState s, double skin) {
  // A few disks exactly on cell edges and at the box's edges.
  double d_max = 0;
  for (double v : s.diameter) d_max = std::max(d_max, v);
  const double width = s.L / int(s.L / (d_max + skin));
  for (int k = 0; k < 6; ++k) {
    s.x[k * 7] = k < 3 ? width * (k + 1) : 0.0;
    s.y[k * 7] = k < 3 ? width * k : std::nextafter(s.L, 0.0);
  }
  for (int parts : {1, 3}) {
    for (bool slots : {true, false}) {
      SCOPED_TRACE("parts " + std::to_string(parts) + (slots ? ", slots" : ", no slots"));
      expect_lists_are_the_brute_force(s, skin, parts, slots);
    }
  }
}

void expect_lists_are_the_brute_force(const SystemState& s, double skin, int parts, bool slots) {
  const int n = int(s.size());
  LeesEdwardsBox box(s.L, s.strain);
  NeighborList list;
  list.skin = skin;
  list.partitions = parts;
  list.slots = slots;  // a frictionless run's list keeps no outer slot per near pair
  ASSERT_TRUE(build_neighbor_list(s.x.data(), s.y.data(), s.diameter.data(), n, box, s.strain, list,
                                  nullptr, nullptr)
                  .ok());
  ASSERT_FALSE(list.brute_force);
  if (n < 50) {
    ASSERT_EQ(int(s.L / list.r_list_max), 4);  // the smallest grid is the one meant
  }
  ASSERT_EQ(list.row_start.size(), size_t(n + 1));
  int64_t pairs = 0;
  for (int i = 0; i < n; ++i) {
    std::vector<int32_t> want;
    for (int j = i + 1; j < n; ++j) {
      double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
      box.minimum_image(dx, dy);
      const double reach = 0.5 * (s.diameter[i] + s.diameter[j]) + skin;
      if (dx * dx + dy * dy < reach * reach) want.push_back(j);
    }
    const std::vector<int32_t> got(list.partner.begin() + list.row_start[i],
                                   list.partner.begin() + list.row_start[i + 1]);
    ASSERT_EQ(got, want) << "row " << i;
    pairs += int64_t(want.size());
    // The near row: the listed pairs within sigma_ij + near_skin, with their outer slots.
    std::vector<int32_t> want_near, want_slot;
    for (int32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const int j = list.partner[k];
      double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
      box.minimum_image(dx, dy);
      const double reach = 0.5 * (s.diameter[i] + s.diameter[j]) + list.near_skin;
      if (dx * dx + dy * dy < reach * reach) {
        want_near.push_back(j);
        want_slot.push_back(k);
      }
    }
    const std::vector<int32_t> got_near(list.near_partner.begin() + list.near_start[i],
                                        list.near_partner.begin() + list.near_start[i + 1]);
    ASSERT_EQ(got_near, want_near) << "near row " << i;
    if (slots) {
      const std::vector<int32_t> got_slot(list.near_slot.begin() + list.near_start[i],
                                          list.near_slot.begin() + list.near_start[i + 1]);
      ASSERT_EQ(got_slot, want_slot) << "near row " << i;
    }
    for (int32_t q = list.near_start[i]; q < list.near_start[i + 1]; ++q) {
      ASSERT_EQ(list.near_row[q], i);
    }
  }
  EXPECT_GT(pairs, 2 * n);  // dense enough that rows are not trivially empty
  ASSERT_EQ(list.near_start.size(), size_t(n + 1));
  EXPECT_EQ(size_t(list.near_start[n]), list.near_pairs());  // no pair past the last row's
  EXPECT_EQ(list.near_row.size(), list.near_pairs());
  EXPECT_EQ(list.near_slot.size(), slots ? list.near_pairs() : 0);
  EXPECT_LT(list.near_pairs(), list.pairs());  // the near reach leaves some out
  if (parts == 1) return;
  // Cross pairs of part t: the near pairs from rows before it into it, ascending.
  ASSERT_EQ(list.cross_start.size(), size_t(parts + 1));
  for (int t = 0; t < parts; ++t) {
    std::vector<int32_t> want;
    for (int32_t q = 0; q < int32_t(list.near_pairs()); ++q) {
      if (list.near_row[q] < list.part(t).begin && list.near_partner[q] >= list.part(t).begin &&
          list.near_partner[q] < list.part(t).end)
        want.push_back(q);
    }
    const std::vector<int32_t> got(list.cross_pair.begin() + list.cross_start[t],
                                   list.cross_pair.begin() + list.cross_start[t + 1]);
    EXPECT_EQ(got, want) << "part " << t;
  }
  ASSERT_EQ(list.cross_row.size(), list.cross_pair.size());
  for (size_t k = 0; k < list.cross_pair.size(); ++k) {
    EXPECT_EQ(list.cross_row[k], list.near_row[list.cross_pair[k]]) << "cross pair " << k;
  }
  if (n > kRowChunk) {  // parts take whole chunks of rows: with one chunk, one part has them all
    EXPECT_FALSE(list.cross_pair.empty());
  }
}

TEST(NeighborList, RowsAreTheBruteForceOnAnyGridInAnyOrder) {
  const double skin = 0.2;
  for (int n : {48, 300, 2000}) {  // 4, 11 and 30 cells across
    for (double strain : {0.0, 0.13, 0.5, 0.77, 0.999, 3.31}) {
      SCOPED_TRACE("n " + std::to_string(n) + " strain " + std::to_string(strain));
      const auto s = sj::test::random_state(n, 0.84, 3 + uint64_t(strain * 100), strain, 0.0);
      {
        SCOPED_TRACE("random order");
        expect_rows_are_the_brute_force(s, skin);
      }
      Dynamics d;  // the working arrays are in the cell order of a block start
      ASSERT_TRUE(load_dynamics(d, s, ContactParams{}, 0.0, 0.05, 1, skin).ok());
      SCOPED_TRACE("cell order");
      expect_rows_are_the_brute_force(d.s, skin);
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
    const auto near = near_ids(d);
    for (const auto& pr : contacts(now)) {
      ASSERT_TRUE(listed.count(pr)) << "contact " << pr.first << "-" << pr.second << " missing at step " << step;
      ASSERT_TRUE(near.count(pr)) << "contact " << pr.first << "-" << pr.second << " not in the near list at step " << step;
    }
  }
  EXPECT_GT(d.list.builds, 2);
  EXPECT_GT(d.list.prunes, 2 * d.list.builds);  // the near list is pruned between rebuilds
  EXPECT_GT(d.s.strain, 1.5);  // the offset went past L at least once
}

// The near list only leaves out pairs out of contact, so a run that prunes gives bitwise the run
// whose near list is the whole outer list, with and without friction (history slots kept).
void expect_pruning_changes_no_bits(double mu) {
  auto s = sj::test::random_state(400, 0.86, 11, 0.2, 0.05);
  ContactParams p;
  p.mu = mu;
  Dynamics pruned, whole;
  ASSERT_TRUE(load_dynamics(pruned, s, p, 0.01, 0.02, 1, 0.2).ok());
  ASSERT_TRUE(load_dynamics(whole, s, p, 0.01, 0.02, 1, 0.2).ok());
  auto unpruned = [&] {  // near skin = skin: the near list is the outer list
    whole.list.near_skin = whole.list.skin;
    whole.list.r_near_max = whole.list.r_list_max;
    prune_list(whole);  // with the history: it is aligned with the near list
  };
  unpruned();
  StepSample a, b;
  for (int step = 0; step < 600; ++step) {
    const int64_t builds = whole.list.builds;
    ASSERT_TRUE(sllod_step(pruned, step % 10 == 0 ? &a : nullptr)) << pruned.failure;
    ASSERT_TRUE(sllod_step(whole, step % 10 == 0 ? &b : nullptr)) << whole.failure;
    if (whole.list.builds != builds) unpruned();
    ASSERT_EQ(pruned.s.x, whole.s.x) << "step " << step;
    ASSERT_EQ(pruned.s.px, whole.s.px) << "step " << step;
    ASSERT_EQ(pruned.s.omega, whole.s.omega) << "step " << step;
    if (step % 10 == 0) {
      ASSERT_EQ(a.contacts.sxy, b.contacts.sxy) << "step " << step;
    }
  }
  EXPECT_LT(pruned.list.near_pairs(), whole.list.near_pairs());
  EXPECT_GT(pruned.list.prunes, pruned.list.builds);
  EXPECT_EQ(export_state(pruned).contacts.size(), export_state(whole).contacts.size());
  const auto ca = export_state(pruned).contacts, cb = export_state(whole).contacts;
  for (size_t k = 0; k < ca.size(); ++k) ASSERT_EQ(ca[k].u_t, cb[k].u_t);
}

TEST(NeighborList, NearListPruningChangesNoBitsFrictionless) { expect_pruning_changes_no_bits(0.0); }
TEST(NeighborList, NearListPruningChangesNoBitsFrictional) { expect_pruning_changes_no_bits(0.5); }

}  // namespace
