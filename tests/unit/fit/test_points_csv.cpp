// POINTS.csv reader: columns in any order, extra columns ignored, empty cells missing, and bad
// cells reported with their line and column.
#include <gtest/gtest.h>

#include <cmath>

#include "common/fit/fit.hpp"

namespace sj::fit {
namespace {

TEST(PointsCsv, ReadsKnownColumnsInAnyOrderAndIgnoresExtras) {
  auto r = parse_points_csv(
      "note,mu,phi,S,S_err,N,samples\r\n"
      "a,0.20,0.83,1e-3,1e-5,4000,12\r\n"
      "\n"
      "b, 2.0 ,0.85,,,,\n");
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const auto& p = r.value();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].phi, 0.83);
  EXPECT_EQ(p[0].mu, 0.2);
  EXPECT_EQ(p[0].mu_text, "0.20");
  EXPECT_EQ(p[0].S, 1e-3);
  EXPECT_EQ(p[0].N, 4000);
  EXPECT_EQ(p[0].samples, 12);
  EXPECT_TRUE(std::isnan(p[0].P));  // column absent
  EXPECT_TRUE(std::isnan(p[0].gamma_dot));
  EXPECT_EQ(p[1].mu_text, "2.0");
  EXPECT_TRUE(std::isnan(p[1].S));  // empty cell
  EXPECT_EQ(p[1].samples, 0);
}

TEST(PointsCsv, OptionalEffectiveSamplesAndCovarianceColumns) {
  auto r = parse_points_csv(
      "phi,N,jammed_fraction,samples,samples_effective,S,S_err,P,P_err,S_P_cov,protocol\n"
      "0.84,256,0.5,40,12.5,1,0.1,2,0.2,0.01,dt=0.01\n"
      "0.85,256,0.75,40,,1,0.1,2,0.2,,dt=0.01\n");
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const auto& p = r.value();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].samples_effective, 12.5);
  EXPECT_EQ(p[0].S_P_cov, 0.01);
  EXPECT_TRUE(std::isnan(p[1].samples_effective));
  EXPECT_TRUE(std::isnan(p[1].S_P_cov));
  EXPECT_TRUE(p[0].seeds.empty());
}

TEST(PointsCsv, SeedRowsAreAggregatedIntoOnePointPerStatePoint) {
  auto r = parse_points_csv(
      "phi,gamma_dot,mu,N,seed,S,S_err,P,P_err,jammed_fraction,samples,samples_effective\n"
      "0.84,1e-6,0,256,1,1.0,0.1,10,1,0.25,40,10\n"
      "0.85,1e-6,0,256,1,2.0,0.1,20,1,0.5,40,10\n"
      "0.84,1e-6,0,256,2,3.0,0.1,30,1,0.75,40,20\n");
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  const auto& p = r.value();
  ASSERT_EQ(p.size(), 2u);  // first-appearance order: 0.84 then 0.85
  EXPECT_EQ(p[0].phi, 0.84);
  ASSERT_EQ(p[0].seeds.size(), 2u);
  EXPECT_DOUBLE_EQ(p[0].S, 2.0);
  EXPECT_DOUBLE_EQ(p[0].S_err, 1.0);  // seed scatter sqrt(2) / sqrt(2) beats 0.1 / sqrt(2)
  EXPECT_DOUBLE_EQ(p[0].jammed_fraction, 0.5);
  EXPECT_EQ(p[0].samples, 80);
  EXPECT_DOUBLE_EQ(p[0].samples_effective, 30);
  EXPECT_EQ(p[1].seeds.size(), 1u);
  EXPECT_DOUBLE_EQ(p[1].S, 2.0);
}

// Errors and means up to the largest double combine over seeds without overflow (an S_err of
// 1e160 squared is inf: found by fuzz_points_csv, corpus/points_csv/seed_error_squared_overflows),
// and a combination that does leave the ranges is refused like a row, naming the point's line.
TEST(PointsCsv, SeedRowsOfHugeValuesCombineOrAreRefused) {
  auto one = parse_points_csv("phi,N,seed,S,S_err\n0.85,256,0,2.0,0.1e161\n");
  ASSERT_TRUE(one.ok()) << one.error().to_string();
  EXPECT_EQ(one.value()[0].S_err, 1e160);
  auto two =
      parse_points_csv("phi,N,seed,S,S_err\n0.85,256,0,1e308,1e160\n0.85,256,1,1e308,1e160\n");
  ASSERT_TRUE(two.ok()) << two.error().to_string();
  EXPECT_EQ(two.value()[0].S, 1e308);
  EXPECT_DOUBLE_EQ(two.value()[0].S_err, std::sqrt(2.0) * 1e160 / 2);
  // The seeds scatter by 1e300 in S and P with correlated errors: rho * S_err * P_err = inf.
  auto cov = parse_points_csv(
      "phi,N,seed,S,S_err,P,P_err,S_P_cov\n0.84,256,1,1e300,1,1e300,1,0.5\n"
      "0.84,256,2,-1e300,1,-1e300,1,0.5\n");
  ASSERT_FALSE(cov.ok());
  EXPECT_EQ(cov.error().field, "S_P_cov");
  EXPECT_NE(cov.error().message.find("line 2"), std::string::npos) << cov.error().message;
  EXPECT_NE(cov.error().message.find("seeds together"), std::string::npos) << cov.error().message;
}

TEST(PointsCsv, SeedColumnErrorsNameIt) {
  auto dup = parse_points_csv("phi,N,seed,S\n0.84,256,1,1\n0.84,256,1,2\n");
  ASSERT_FALSE(dup.ok());
  EXPECT_EQ(dup.error().field, "seed");
  EXPECT_NE(dup.error().message.find("line 3"), std::string::npos) << dup.error().message;
  EXPECT_NE(dup.error().message.find("appears twice"), std::string::npos);
  auto empty = parse_points_csv("phi,N,seed,S\n0.84,256,,1\n");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().field, "seed");
  auto cov = parse_points_csv("phi,S,S_err,P,P_err,S_P_cov\n0.84,1,0.1,1,0.1,0.5\n");
  ASSERT_FALSE(cov.ok());
  EXPECT_EQ(cov.error().field, "S_P_cov");
  EXPECT_NE(cov.error().message.find("line 2"), std::string::npos) << cov.error().message;
}

void expect_error(const std::string& text, const std::string& field, const std::string& part) {
  auto r = parse_points_csv(text);
  ASSERT_FALSE(r.ok()) << text;
  EXPECT_EQ(r.error().field, field);
  EXPECT_NE(r.error().message.find(part), std::string::npos) << r.error().message;
}

TEST(PointsCsv, BadCellsNameLineAndColumn) {
  expect_error("phi,S\n0.8,1\n0.81,abc\n", "S", "line 3, column S: 'abc' is not a number");
  expect_error("phi,S\n0.8,inf\n", "S", "line 2, column S: 'inf' is not a finite number");
  expect_error("phi,N\n0.8,12.5\n", "N", "line 2, column N: '12.5' is not a non-negative integer");
  expect_error("phi,samples\n0.8,-3\n", "samples", "line 2, column samples");
  expect_error("phi,S_err\n0.8,-0.1\n", "S_err", "line 2, column S_err: must be >= 0");
  expect_error("phi,jammed_fraction\n0.8,1.5\n", "jammed_fraction",
               "line 2, column jammed_fraction");
  expect_error("phi\n1.5\n", "phi", "line 2, column phi: must be in (0, 1)");
  expect_error("phi,S\n,1\n", "phi", "line 2, column phi: is empty");
}

TEST(PointsCsv, StructuralErrors) {
  expect_error("", "header", "header row is required");
  expect_error("S,P\n1,2\n", "phi", "no phi column");
  expect_error("phi,S,S\n", "S", "appears twice");
  expect_error("phi,S\n0.8,1,2\n", "", "line 2: 3 cells, but the header has 2");
}

TEST(PointsCsv, MissingFileIsAnError) {
  auto r = read_points_csv("/nonexistent/points.csv");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace sj::fit
