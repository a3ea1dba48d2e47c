// Seed aggregation of job summaries into points: grouping, combined errors, jammed fraction
// weighting, filters and the POINTS.csv text.
#include <gtest/gtest.h>

#include <cmath>

#include "server/points.hpp"

namespace sj::server {
namespace {

DoneJob done(int64_t id, double phi, int64_t seed, double S, double S_err,
             std::optional<double> jf = std::nullopt, int64_t samples = 10) {
  DoneJob d;
  d.id = id;
  d.phi = phi;
  d.gamma_dot = jf ? 0.0 : 1e-4;
  d.N = 64;
  d.method = jf ? "qs" : "sllod";
  d.seed = seed;
  d.summary = {{"S", S}, {"S_err", S_err}, {"P", 2 * S}, {"P_err", S_err}, {"samples", samples}};
  if (jf) {
    d.summary["jammed_fraction"] = *jf;
    d.summary["jammed_samples"] = samples;
  }
  return d;
}

TEST(Combine, UsesPropagatedErrorWhenSeedsAgree) {
  Combined c = combine({1.0, 1.0}, {0.3, 0.4});
  EXPECT_DOUBLE_EQ(c.mean, 1.0);
  EXPECT_DOUBLE_EQ(c.err, 0.25);  // sqrt(0.09 + 0.16) / 2
}

TEST(Combine, UsesSeedScatterWhenLargerThanTheErrorBars) {
  Combined c = combine({1.0, 3.0}, {0.01, 0.01});
  EXPECT_DOUBLE_EQ(c.mean, 2.0);
  EXPECT_DOUBLE_EQ(c.err, std::sqrt(2.0) / std::sqrt(2.0));  // sample sd sqrt(2), over sqrt(n)
}

TEST(AggregatePoints, GroupsSeedsOfOneStatePointOnly) {
  std::vector<DoneJob> jobs = {done(1, 0.84, 0, 1.0, 0.1), done(2, 0.84, 1, 1.0, 0.1),
                               done(3, 0.85, 0, 5.0, 0.1)};
  auto rows = aggregate_points(jobs, {});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows[0].phi, 0.84);
  EXPECT_EQ(rows[0].job_ids, (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(rows[0].samples, 20);
  EXPECT_DOUBLE_EQ(rows[0].S.err, std::sqrt(0.02) / 2);
  EXPECT_DOUBLE_EQ(rows[1].S.mean, 5.0);
}

TEST(AggregatePoints, JammedFractionIsWeightedBySamples) {
  std::vector<DoneJob> jobs = {done(1, 0.84, 0, 1e-6, 0, 1.0, 30), done(2, 0.84, 1, 1e-6, 0, 0.0, 10)};
  auto rows = aggregate_points(jobs, {});
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_TRUE(rows[0].jammed_fraction);
  EXPECT_DOUBLE_EQ(*rows[0].jammed_fraction, 0.75);
  EXPECT_EQ(rows[0].samples, 40);
}

TEST(AggregatePoints, FiltersByMethodAndMu) {
  std::vector<DoneJob> jobs = {done(1, 0.84, 0, 1.0, 0.1), done(2, 0.84, 0, 1.0, 0.1, 0.5)};
  jobs[0].mu = 0.2;
  PointFilter f;
  f.method = "qs";
  EXPECT_EQ(aggregate_points(jobs, f).size(), 1u);
  f = {};
  f.mu = 0.2;
  auto rows = aggregate_points(jobs, f);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].method, "sllod");
}

TEST(PointsCsv, HasTheInterfaceColumnsAndRoundTripDoubles) {
  auto rows = aggregate_points({done(1, 0.1 + 0.2, 0, 1.0 / 3.0, 0.1)}, {});
  std::string csv = to_csv(rows);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "phi,gamma_dot,mu,N,S,S_err,P,P_err,jammed_fraction,samples");
  EXPECT_NE(csv.find("0.30000000000000004,0.0001,0,64,0.3333333333333333,0.1,"), std::string::npos)
      << csv;
  EXPECT_NE(csv.find(",,10\n"), std::string::npos) << csv;  // no jammed_fraction for SL
}

}  // namespace
}  // namespace sj::server
