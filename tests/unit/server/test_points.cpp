// Seed aggregation of job summaries into points: grouping, combined errors, jammed fraction
// weighting, filters and the POINTS.csv text.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>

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
            "phi,gamma_dot,mu,N,S,S_err,P,P_err,jammed_fraction,samples,samples_effective,S_P_cov,"
            "protocol");
  EXPECT_NE(csv.find("0.30000000000000004,0.0001,0,64,0.3333333333333333,0.1,"), std::string::npos)
      << csv;
  // No jammed_fraction or effective count for SL, no S_P_cov reported, then the protocol id.
  EXPECT_NE(csv.find(",,10,,," + rows[0].protocol.id + "\n"), std::string::npos) << csv;
}

DoneJob with_spec(DoneJob d, double dt, const std::string& version = "v1") {
  d.spec = {{"phi", d.phi}, {"gamma_dot", d.gamma_dot}, {"mu", d.mu},      {"N", d.N},
            {"seed", d.seed}, {"method", d.method},     {"dt", dt}, {"strain_measure", 2.0}};
  d.engine_version = version;
  return d;
}

TEST(AggregatePoints, SeparatesProtocolsAtOneStatePoint) {
  std::vector<DoneJob> jobs = {with_spec(done(1, 0.84, 0, 1.0, 0.1), 0.05),
                               with_spec(done(2, 0.84, 1, 1.0, 0.1), 0.05),
                               with_spec(done(3, 0.84, 0, 9.0, 0.1), 0.02),
                               with_spec(done(4, 0.84, 2, 7.0, 0.1), 0.05, "v0")};
  auto rows = aggregate_points(jobs, {});
  ASSERT_EQ(rows.size(), 3u);
  std::map<std::string, std::vector<int64_t>> by_protocol;
  for (const auto& r : rows) by_protocol[r.protocol.id] = r.job_ids;
  const Protocol p05 = protocol_of(jobs[0].spec, "v1");
  EXPECT_EQ(by_protocol[p05.id], (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(by_protocol[protocol_of(jobs[2].spec, "v1").id], (std::vector<int64_t>{3}));
  EXPECT_EQ(by_protocol[protocol_of(jobs[3].spec, "v0").id], (std::vector<int64_t>{4}));
  // The fields are the spec without the state point and seed, plus the engine version.
  EXPECT_EQ(p05.fields, (nlohmann::json{{"method", "sllod"}, {"dt", 0.05}, {"strain_measure", 2.0},
                                        {"engine_version", "v1"}}));
  EXPECT_EQ(p05.id.size(), 12u);
  PointFilter f;
  f.protocol = p05.id;
  ASSERT_EQ(aggregate_points(jobs, f).size(), 1u);
}

TEST(AggregatePoints, SumsEffectiveSamplesAndCombinesTheCovariance) {
  DoneJob a = done(1, 0.84, 0, 1.0, 0.1, 1.0, 30), b = done(2, 0.84, 1, 1.0, 0.1, 0.0, 10);
  a.summary["jammed_samples_effective"] = 12.5;  // b predates the field: counts its 10 samples
  a.summary["S_P_cov"] = 4e-3;
  auto rows = aggregate_points({a, b}, {});
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_TRUE(rows[0].samples_effective);
  EXPECT_DOUBLE_EQ(*rows[0].samples_effective, 22.5);
  EXPECT_FALSE(rows[0].S_P_cov) << "a seed without S_P_cov makes the point's unknown";
  b.summary["S_P_cov"] = 2e-3;
  rows = aggregate_points({a, b}, {});
  ASSERT_TRUE(rows[0].S_P_cov);
  // The seeds agree, so the errors are the propagated ones and cov = sum cov_i / n^2.
  EXPECT_NEAR(*rows[0].S_P_cov, 6e-3 / 4, 1e-15);
  EXPECT_EQ(rows[0].point.seeds.size(), 2u) << "the fit point keeps its seeds for the bootstrap";
  EXPECT_TRUE(nlohmann::json(to_json(rows[0])["samples_effective"]).is_number());
}

TEST(PointsCsv, PerSeedRowsCarrySeedAndJob) {
  auto rows = aggregate_points({done(7, 0.84, 3, 1.0, 0.1), done(9, 0.84, 5, 2.0, 0.1)}, {});
  std::string csv = to_seed_csv(rows);
  std::istringstream in(csv);
  std::string header, l1, l2, extra;
  std::getline(in, header);
  std::getline(in, l1);
  std::getline(in, l2);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(header.substr(header.size() - 17), "protocol,seed,job");
  EXPECT_EQ(l1.substr(l1.size() - 4), ",3,7");
  EXPECT_EQ(l2.substr(l2.size() - 4), ",5,9");
  EXPECT_NE(l2.find(",2,0.1,4,0.1,"), std::string::npos) << l2;  // that seed's own S, S_err, P
}

}  // namespace
}  // namespace sj::server
