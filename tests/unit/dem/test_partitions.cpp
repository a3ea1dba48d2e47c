// Threads own ranges of rows (row_partition.hpp); pairs that cross into a later range are
// evaluated by both owners. These tests check the ranges, the cross-pair lists against brute
// force, and that forces, torques, history, stress and whole trajectories are bitwise the same
// for 1 to 5 parts, with and without the half kick fused into the force loop.
#include <gtest/gtest.h>

#include <cstdint>
#include <set>
#include <string>
#include <tuple>

#include "common/dem/dynamics.hpp"
#include "common/dem/row_partition.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;
using sj::test::frictional_state;

namespace {

TEST(RowPartition, RangesCoverAllRowsInWholeChunksAndOwnerInvertsThem) {
  for (int64_t n : {1, 255, 256, 257, 1000, 1200, 5000}) {
    for (int parts = 1; parts <= 6; ++parts) {
      int64_t next = 0;
      for (int t = 0; t < parts; ++t) {
        const RowRange r = row_range(n, parts, t);
        EXPECT_EQ(r.begin, next) << n << " " << parts << " " << t;
        EXPECT_LE(r.begin, r.end);
        if (r.end < n) {
          EXPECT_EQ(r.end % kRowChunk, 0);
        }
        for (int64_t i = r.begin; i < r.end; ++i) ASSERT_EQ(part_of(even_bounds(n, parts), i), t);
        next = r.end;
      }
      EXPECT_EQ(next, n);
    }
  }
}

TEST(RowPartition, CrossPairsAreExactlyThePairsIntoALaterRangeInRowOrder) {
  const SystemState s = sj::test::random_state(1200, 0.86, 3, 0.37, 0.2);
  for (int parts : {2, 3, 5}) {
    Dynamics d;
    ASSERT_TRUE(load_dynamics(d, s, ContactParams{}, 0.1, 0.05, parts, 0.2).ok());
    const NeighborList& l = d.list;
    const int64_t n = int64_t(s.size());
    ASSERT_EQ(l.partitions, parts);
    ASSERT_EQ(int(l.cross_start.size()), parts + 1);
    int64_t crossing = 0;
    for (int t = 0; t < parts; ++t) {
      std::vector<std::pair<int32_t, int32_t>> expected;  // (q, row), ascending in q
      for (int64_t i = 0; i < n; ++i)
        for (int32_t q = l.near_start[i]; q < l.near_start[i + 1]; ++q)
          if (part_of(l.part_bounds, i) != t && part_of(l.part_bounds, l.near_partner[q]) == t)
            expected.push_back({q, int32_t(i)});
      std::vector<std::pair<int32_t, int32_t>> got;
      for (int32_t a = l.cross_start[t]; a < l.cross_start[t + 1]; ++a)
        got.push_back({l.cross_pair[a], l.cross_row[a]});
      EXPECT_EQ(got, expected) << "part " << t << " of " << parts;
      crossing += int64_t(got.size());
    }
    EXPECT_GT(crossing, 0) << "the test state must have pairs across ranges";
    EXPECT_EQ(l.cross_start[0], l.cross_start[1]) << "nothing comes before the first range";
  }
}

// Steps in groups (sllod_steps: on one part each step's force loop does the next step's first
// half behind its kicks) give the bits of single steps: both laws, both loop forms, through prunes
// and rebuilds; and with 2 and 3 parts (in order on one thread, and on two threads), which keep
// the first half a pass of its own.
class StepGroups : public ::testing::TestWithParam<double> {};

TEST_P(StepGroups, GiveTheBitsOfSingleSteps) {
  ContactParams p;
  p.mu = GetParam();
  const SystemState s = frictional_state(1500, 0.87, 16, 0.37);
  struct Setup {
    int threads, parts;
    int64_t pair_loop_rows;
  };
  for (const Setup& u : {Setup{1, 1, INT64_MAX}, Setup{1, 1, 0}, Setup{1, 2, INT64_MAX},
                         Setup{1, 3, 0}, Setup{1, 3, INT64_MAX}, Setup{2, 2, INT64_MAX}}) {
    std::vector<SystemState> ends;
    std::vector<double> samples;
    int64_t prunes = 0;
    for (const bool grouped : {false, true}) {
      Dynamics d;
      d.ws.pair_loop_rows = u.pair_loop_rows;
      ASSERT_TRUE(load_dynamics(d, s, p, 0.2, 0.02, u.threads, 0.2).ok());
      if (d.list.partitions != u.parts) {
        d.list.partitions = u.parts;  // parts in order on the caller's thread
        ASSERT_TRUE(rebuild_list(d).ok());
        ASSERT_TRUE(refresh_forces(d, nullptr).ok());
      }
      ASSERT_EQ(d.list.partitions, u.parts);
      StepSample sample;
      for (int g = 0; g < 15; ++g) {
        if (grouped) {
          ASSERT_TRUE(sllod_steps(d, 10, &sample));
        } else {
          for (int k = 0; k < 10; ++k) ASSERT_TRUE(sllod_step(d, k == 9 ? &sample : nullptr));
        }
        ASSERT_FALSE(d.drifted_ahead);
        samples.push_back(sample.contacts.sxy);
        samples.push_back(sample.kinetic.pxpy);
      }
      prunes = d.list.prunes;
      ends.push_back(export_state(d));
    }
    const std::string where = "threads " + std::to_string(u.threads) + " parts " +
                              std::to_string(u.parts) + " loop from " +
                              std::to_string(u.pair_loop_rows);
    EXPECT_GT(prunes, 1) << where;
    EXPECT_EQ(ends[0].x, ends[1].x) << where;
    EXPECT_EQ(ends[0].y, ends[1].y) << where;
    EXPECT_EQ(ends[0].px, ends[1].px) << where;
    EXPECT_EQ(ends[0].py, ends[1].py) << where;
    EXPECT_EQ(ends[0].omega, ends[1].omega) << where;
    ASSERT_EQ(ends[0].contacts.size(), ends[1].contacts.size()) << where;
    for (size_t c = 0; c < ends[0].contacts.size(); ++c)
      EXPECT_EQ(ends[0].contacts[c].u_t, ends[1].contacts[c].u_t) << where;
    const size_t half = samples.size() / 2;
    for (size_t k = 0; k < half; ++k) EXPECT_EQ(samples[k], samples[half + k]) << where << " " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Laws, StepGroups, ::testing::Values(0.0, 0.4));

// The parts list and prune their rows at once, then join in part order (neighbor_list.cpp): the
// outer and near lists must be the one part's, whatever the bounds, an empty part included.
TEST(RowPartition, NearListIsTheSameForAnyPartsAndBounds) {
  ContactParams p;
  p.mu = 0.4;  // the history keeps pairs near: the prune's `keep` rule is exercised too
  const SystemState s = frictional_state(2600, 0.87, 14, 0.37);
  Dynamics one;
  ASSERT_TRUE(load_dynamics(one, s, p, 0.2, 0.02, 1, 0.2).ok());
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(sllod_step(one, nullptr));
  const std::vector<std::vector<int64_t>> bounds = {
      {0, 1280, 2600}, {0, 256, 2304, 2600}, {0, 256, 256, 2600}, {0, 512, 1024, 1536, 2048, 2600}};
  for (const auto& b : bounds) {
    Dynamics d;
    const int parts = int(b.size()) - 1;
    ASSERT_TRUE(load_dynamics(d, s, p, 0.2, 0.02, parts, 0.2).ok());
    for (int k = 0; k < 40; ++k) ASSERT_TRUE(sllod_step(d, nullptr));
    d.list.part_bounds = b;
    d.ws.part_seconds.clear();  // nothing measured: the rebuild keeps these bounds
    for (bool rebuild : {true, false}) {
      if (rebuild) {
        ASSERT_TRUE(rebuild_list(one).ok());
        ASSERT_TRUE(rebuild_list(d).ok());
      } else {
        prune_list(one);
        prune_list(d);
      }
      ASSERT_EQ(d.list.part_bounds, b);
      const std::string what = std::to_string(parts) + (rebuild ? " parts, rebuilt" : " parts");
      EXPECT_EQ(d.list.row_start, one.list.row_start) << what;
      EXPECT_EQ(d.list.partner, one.list.partner) << what;
      EXPECT_EQ(d.list.near_start, one.list.near_start) << what;
      EXPECT_EQ(d.list.near_partner, one.list.near_partner) << what;
      EXPECT_EQ(d.list.near_slot, one.list.near_slot) << what;
      EXPECT_EQ(d.list.near_row, one.list.near_row) << what;
      EXPECT_EQ(d.list.near_sigma, one.list.near_sigma) << what;
      EXPECT_EQ(d.ut, one.ut) << what;
      EXPECT_LT(d.list.near_pairs(), d.list.pairs()) << "the prune must drop pairs to move any";
    }
  }
}

TEST(RowPartition, BalancedBoundsGiveTheSlowPartFewerRowsInWholeChunks) {
  const std::vector<int64_t> even = even_bounds(8000, 2);
  ASSERT_EQ(even, (std::vector<int64_t>{0, 4096, 8000}));
  // Part 0 took twice as long per row: it should move halfway to a third of the rows.
  const std::vector<int64_t> b = balanced_bounds(even, {2.0 * 4096, 1.0 * 3904});
  EXPECT_EQ(b.front(), 0);
  EXPECT_EQ(b.back(), 8000);
  EXPECT_EQ(b[1] % kRowChunk, 0);
  EXPECT_LT(b[1], 4096);
  EXPECT_NEAR(double(b[1]), 0.5 * (4096 + 8000.0 / 3), kRowChunk);
  // Equal speeds keep the split; unmeasured or empty parts leave the bounds as they are.
  EXPECT_EQ(balanced_bounds(even, {4096, 3904}), even);
  EXPECT_EQ(balanced_bounds(even, {0.0, 1.0}), even);
  // A part never loses its last chunk, however slow.
  const std::vector<int64_t> three = even_bounds(1024, 3);
  for (int k = 0; k < 20; ++k) {
    const std::vector<int64_t> c = balanced_bounds(three, {1e9, 1e-9, 1e-9});
    for (int t = 0; t < 3; ++t) EXPECT_GE(c[t + 1] - c[t], kRowChunk);
  }
}

// Bounds anywhere (whole chunks) give the same bits: forced uneven bounds, then a run.
TEST(RowPartition, UnevenBoundsChangeNoBit) {
  for (double mu : {0.0, 0.4}) {
    ContactParams p;
    p.mu = mu;
    const SystemState s = frictional_state(2600, 0.87, 14, 0.37);
    Dynamics one, uneven;
    ASSERT_TRUE(load_dynamics(one, s, p, 0.2, 0.02, 1, 0.2).ok());
    ASSERT_TRUE(load_dynamics(uneven, s, p, 0.2, 0.02, 3, 0.2).ok());
    uneven.list.part_bounds = {0, 256, 2304, 2600};
    uneven.ws.part_seconds.clear();  // nothing measured: the rebuild keeps these bounds
    ASSERT_TRUE(rebuild_list(uneven).ok());
    ASSERT_EQ(uneven.list.part_bounds, (std::vector<int64_t>{0, 256, 2304, 2600}));
    ASSERT_TRUE(refresh_forces(one, nullptr).ok());
    ASSERT_TRUE(refresh_forces(uneven, nullptr).ok());
    EXPECT_EQ(one.f.fx, uneven.f.fx);
    for (int k = 0; k < 80; ++k) {
      ASSERT_TRUE(sllod_step(one, nullptr));
      ASSERT_TRUE(sllod_step(uneven, nullptr));
    }
    EXPECT_EQ(export_state(one).x, export_state(uneven).x);
    EXPECT_EQ(export_state(one).omega, export_state(uneven).omega);
  }
}

struct Snapshot {
  std::vector<double> fx, fy, torque, ut_next;
  double sxx, sxy, syx, syy, overlap;
  int64_t contacts, overlap_i;
  auto key() const {
    return std::tie(fx, fy, torque, ut_next, sxx, sxy, syx, syy, overlap, contacts, overlap_i);
  }
};

// pair_loop_rows: from how many disks the force loop runs as one loop over pairs (forces.hpp).
Snapshot evaluate(const SystemState& s, const ContactParams& p, int parts,
                  int64_t pair_loop_rows = kPairLoopRows) {
  Dynamics d;
  d.ws.pair_loop_rows = pair_loop_rows;
  EXPECT_TRUE(load_dynamics(d, s, p, 0.2, 0.05, parts, 0.2).ok());
  StepSample sample;
  EXPECT_TRUE(refresh_forces(d, &sample).ok());
  compute_forces(d, &sample.contacts, false);  // a time step's evaluation, history stepped
  const ContactSums& c = sample.contacts;
  return {d.f.fx, d.f.fy, d.f.torque,          d.ut_next,  c.sxx,          c.sxy,
          c.syx,  c.syy,  c.max_overlap_ratio, c.contacts, c.max_overlap_i};
}

class PartsAgree : public ::testing::TestWithParam<double> {};

TEST_P(PartsAgree, ForcesHistoryAndStressAreBitwiseTheSameForAnyPartCount) {
  ContactParams p;
  p.mu = GetParam();
  const SystemState s = frictional_state(1500, 0.87, 11, 12.9);
  const Snapshot one = evaluate(s, p, 1);
  ASSERT_GT(one.contacts, 0);
  for (int parts = 2; parts <= 5; ++parts) {
    const Snapshot many = evaluate(s, p, parts);
    EXPECT_TRUE(one.key() == many.key()) << parts << " parts differ from one";
  }
}

TEST_P(PartsAgree, TrajectoriesAreBitwiseTheSameForAnyPartCount) {
  ContactParams p;
  p.mu = GetParam();
  const SystemState s = frictional_state(1500, 0.87, 12, 0.37);
  std::vector<SystemState> ends;
  for (int parts : {1, 2, 3}) {
    Dynamics d;
    ASSERT_TRUE(load_dynamics(d, s, p, 0.2, 0.02, parts, 0.2).ok());
    StepSample sample;
    for (int k = 0; k < 120; ++k) ASSERT_TRUE(sllod_step(d, k % 10 == 9 ? &sample : nullptr));
    ends.push_back(export_state(d));
    EXPECT_GT(d.list.prunes, 1) << "the run must cross prunes, which rebuild the cross lists";
  }
  for (size_t k = 1; k < ends.size(); ++k) {
    EXPECT_EQ(ends[0].x, ends[k].x);
    EXPECT_EQ(ends[0].y, ends[k].y);
    EXPECT_EQ(ends[0].px, ends[k].px);
    EXPECT_EQ(ends[0].py, ends[k].py);
    EXPECT_EQ(ends[0].omega, ends[k].omega);
    ASSERT_EQ(ends[0].contacts.size(), ends[k].contacts.size());
    for (size_t c = 0; c < ends[0].contacts.size(); ++c)
      EXPECT_EQ(ends[0].contacts[c].u_t, ends[k].contacts[c].u_t);
  }
}

INSTANTIATE_TEST_SUITE_P(Laws, PartsAgree, ::testing::Values(0.0, 0.4));

// The loop over pairs (large ranges) and the loops per row give the same bits: forces, torques,
// history and stress of one evaluation, and whole sampled trajectories through prunes and
// rebuilds, on one part and on several (cross pairs).
class LoopForms : public ::testing::TestWithParam<double> {};

TEST_P(LoopForms, PairLoopGivesTheRowLoopsBitsInOneEvaluation) {
  ContactParams p;
  p.mu = GetParam();
  const SystemState s = frictional_state(1500, 0.87, 14, 12.9);
  for (int parts : {1, 3}) {
    const Snapshot rows = evaluate(s, p, parts, INT64_MAX);
    const Snapshot pairs = evaluate(s, p, parts, 0);
    ASSERT_GT(rows.contacts, 0);
    EXPECT_TRUE(rows.key() == pairs.key()) << parts << " parts";
  }
}

TEST_P(LoopForms, PairLoopGivesTheRowLoopsTrajectory) {
  ContactParams p;
  p.mu = GetParam();
  const SystemState s = frictional_state(1500, 0.87, 15, 0.37);
  for (int parts : {1, 2}) {
    std::vector<SystemState> ends;
    std::vector<double> stress;
    for (int64_t from : {INT64_MAX, int64_t(0)}) {
      Dynamics d;
      d.ws.pair_loop_rows = from;
      ASSERT_TRUE(load_dynamics(d, s, p, 0.2, 0.02, parts, 0.2).ok());
      StepSample sample;
      for (int k = 0; k < 150; ++k) {
        ASSERT_TRUE(sllod_step(d, k % 10 == 9 ? &sample : nullptr));
        if (k % 10 == 9) stress.push_back(sample.contacts.sxy);
      }
      EXPECT_GT(d.list.prunes, 1);
      ends.push_back(export_state(d));
    }
    EXPECT_EQ(ends[0].x, ends[1].x) << parts << " parts";
    EXPECT_EQ(ends[0].px, ends[1].px);
    EXPECT_EQ(ends[0].py, ends[1].py);
    EXPECT_EQ(ends[0].omega, ends[1].omega);
    ASSERT_EQ(ends[0].contacts.size(), ends[1].contacts.size());
    for (size_t c = 0; c < ends[0].contacts.size(); ++c)
      EXPECT_EQ(ends[0].contacts[c].u_t, ends[1].contacts[c].u_t);
    const size_t half = stress.size() / 2;
    for (size_t k = 0; k < half; ++k) EXPECT_EQ(stress[k], stress[half + k]) << "sample " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Laws, LoopForms, ::testing::Values(0.0, 0.4));

// The fused half kick is the integrator's second kick, applied as each disk's force is final.
TEST(FusedKick, EqualsTheSeparateSecondKickBitwise) {
  for (double mu : {0.0, 0.4}) {
    ContactParams p;
    p.mu = mu;
    const SystemState s = frictional_state(1500, 0.87, 13, 0.37);
    for (int parts : {1, 3}) {
      Dynamics fused, separate;
      ASSERT_TRUE(load_dynamics(fused, s, p, 0.2, 0.02, parts, 0.2).ok());
      ASSERT_TRUE(load_dynamics(separate, s, p, 0.2, 0.02, parts, 0.2).ok());
      const std::vector<double> px0 = fused.s.px;
      compute_forces(fused, nullptr, true);
      compute_forces(separate, nullptr, false);
      const double h = 0.5 * separate.dt, g = separate.gamma_dot;
      for (size_t i = 0; i < s.size(); ++i) {
        const double pyn = separate.s.py[i] + h * separate.f.fy[i];
        separate.s.px[i] = separate.s.px[i] + h * (separate.f.fx[i] - g * pyn);
        separate.s.py[i] = pyn;
        if (mu > 0) separate.s.omega[i] += h * separate.f.torque[i] * separate.inv_inertia[i];
      }
      EXPECT_EQ(fused.f.fx, separate.f.fx);
      EXPECT_EQ(fused.s.px, separate.s.px) << "mu " << mu << " parts " << parts;
      EXPECT_EQ(fused.s.py, separate.s.py);
      EXPECT_EQ(fused.s.omega, separate.s.omega);
      bool moved = false;
      for (size_t i = 0; i < s.size(); ++i) moved |= fused.s.px[i] != px0[i];
      EXPECT_TRUE(moved) << "the kick must change momenta, or the test checks nothing";
    }
  }
}

}  // namespace
