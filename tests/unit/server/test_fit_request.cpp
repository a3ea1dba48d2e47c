// Fit request validation (fields named) and point selection: the model's filter, one protocol
// (most points, then more jobs, or the named one), the request's windows, the jobs fingerprint.
#include <gtest/gtest.h>

#include "server/fit_request.hpp"

namespace sj::server {
namespace {

using nlohmann::json;

PointRow row(const std::string& method, double phi, double gamma_dot, double mu,
             const std::string& protocol, std::vector<int64_t> jobs) {
  PointRow p;
  p.method = method;
  p.phi = phi;
  p.gamma_dot = gamma_dot;
  p.mu = mu;
  p.N = 64;
  p.protocol.id = protocol;
  p.protocol.fields = {{"tag", protocol}};
  p.job_ids = std::move(jobs);
  return p;
}

FitRequest request(const json& body) {
  auto r = parse_fit_request(body);
  EXPECT_TRUE(r) << r.error().to_string();
  return r ? r.value() : FitRequest{};
}

TEST(FitRequest, NamesTheBadField) {
  EXPECT_EQ(parse_fit_request({{"model", "cubic"}}).error().field, "model");
  EXPECT_EQ(parse_fit_request({{"model", "jammed_fraction"}, {"case", "A"}}).error().field, "case");
  EXPECT_EQ(parse_fit_request({{"model", "scaling"}, {"case", "C"}}).error().field, "case");
  EXPECT_EQ(parse_fit_request({{"model", "scaling"}, {"protocol", 3}}).error().field, "protocol");
  EXPECT_EQ(parse_fit_request({{"model", "scaling"}, {"corrections", "yes"}}).error().field,
            "corrections");
  EXPECT_EQ(parse_fit_request({{"model", "scaling"}, {"auto", true}}).error().field, "auto");
  EXPECT_EQ(request({{"model", "scaling"}}).kind(), "scaling/A");
  EXPECT_EQ(request({{"model", "frictional"}}).kind(), "frictional");
}

TEST(SelectPoints, TakesTheProtocolWithMostPointsThenMoreJobs) {
  std::vector<PointRow> all = {
      row("sllod", 0.84, 1e-3, 0, "bbb", {1}),    row("sllod", 0.85, 1e-3, 0, "bbb", {2}),
      row("sllod", 0.84, 1e-3, 0, "aaa", {3, 4}), row("sllod", 0.85, 1e-3, 0, "aaa", {5}),
      row("sllod", 0.86, 1e-3, 0.2, "ccc", {6}),  row("sllod", 0.87, 1e-3, 0.2, "ccc", {7}),
      row("sllod", 0.88, 1e-3, 0.2, "ccc", {8}),  row("qs", 0.84, 0, 0, "ddd", {9})};
  auto sel = select_points(all, request({{"model", "scaling"}}), std::nullopt);
  ASSERT_TRUE(sel);
  // ccc has the most points but mu > 0 (frictional); aaa and bbb tie on points, aaa has more jobs.
  EXPECT_EQ(sel.value().protocol, "aaa");
  EXPECT_EQ(sel.value().jobs, (std::vector<int64_t>{3, 4, 5}));
  EXPECT_EQ(sel.value().other_protocols, std::vector<std::string>{"bbb"});
  EXPECT_EQ(sel.value().protocol_fields, (json{{"tag", "aaa"}}));

  auto named =
      select_points(all, request({{"model", "scaling"}, {"protocol", "bbb"}}), std::nullopt);
  ASSERT_TRUE(named);
  EXPECT_EQ(named.value().jobs, (std::vector<int64_t>{1, 2}));
  EXPECT_NE(named.value().fingerprint, sel.value().fingerprint);
  auto missing =
      select_points(all, request({{"model", "scaling"}, {"protocol", "ccc"}}), std::nullopt);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().field, "protocol");
}

TEST(SelectPoints, AppliesTheWindowsAndFingerprintsTheJobs) {
  std::vector<PointRow> all = {row("sllod", 0.84, 1e-3, 0, "a", {1}),
                               row("sllod", 0.86, 1e-3, 0, "a", {2}),
                               row("sllod", 0.86, 1e-1, 0, "a", {3})};
  auto windowed = select_points(
      all,
      request({{"model", "scaling"}, {"phi_range", {0.85, 0.9}}, {"gamma_dot_range", {0, 0.01}}}),
      std::nullopt);
  ASSERT_TRUE(windowed);
  EXPECT_EQ(windowed.value().jobs, std::vector<int64_t>{2});
  // A new point outside the window leaves the fingerprint alone; one inside changes it.
  all.push_back(row("sllod", 0.80, 1e-3, 0, "a", {4}));
  auto again = select_points(
      all,
      request({{"model", "scaling"}, {"phi_range", {0.85, 0.9}}, {"gamma_dot_range", {0, 0.01}}}),
      std::string("a"));
  EXPECT_EQ(again.value().fingerprint, windowed.value().fingerprint);
  all.push_back(row("sllod", 0.87, 1e-3, 0, "a", {5}));
  again = select_points(
      all,
      request({{"model", "scaling"}, {"phi_range", {0.85, 0.9}}, {"gamma_dot_range", {0, 0.01}}}),
      std::string("a"));
  EXPECT_NE(again.value().fingerprint, windowed.value().fingerprint);
}

}  // namespace
}  // namespace sj::server
