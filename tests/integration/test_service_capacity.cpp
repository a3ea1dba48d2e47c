// Capacity-related behaviour of a real shearjam-server: many idle keep-alive connections do not
// starve a newcomer; /api/points and /api/fits come from a cache that every arrival, submission
// and fit invalidates (never a stale answer); JSON replies are gzipped (level 1) for clients
// that accept it and never brotli-compressed by httplib.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

json qs_summary(double jf) {
  return {{"S", 1e-4}, {"S_err", 1e-6}, {"P", 1e-3}, {"P_err", 1e-5},
          {"jammed_fraction", jf}, {"jammed_samples", 40}, {"samples", 40}};
}

json qs_job(double phi, int seed, const std::string& campaign) {
  return {{"phi", phi}, {"N", 64}, {"method", "qs"}, {"seed", seed}, {"strain_measure", 0.01},
          {"campaign", campaign}};
}

TEST(ServiceCapacity, IdleKeepAliveConnectionsDoNotStarveANewClient) {
  TempDir dir("cap-idle");
  // Idle connections would hold their threads for a minute: only the pool size can help.
  Server srv(dir.path + "/data", {"--keep-alive-seconds", "60", "--http-threads", "160"});
  std::vector<std::unique_ptr<httplib::Client>> idle;
  for (int i = 0; i < 150; ++i) {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", srv.port());
    c->set_keep_alive(true);
    auto r = c->Get("/api/health");
    ASSERT_TRUE(r && r->status == 200) << "client " << i;
    idle.push_back(std::move(c));  // its connection stays open, idle
  }
  httplib::Client late("127.0.0.1", srv.port());
  late.set_read_timeout(20, 0);
  auto r = late.Post("/api/jobs", tiny_job(1).dump(), "application/json");
  ASSERT_TRUE(r) << "the 151st client got no answer";
  EXPECT_EQ(r->status, 201);
}

TEST(ServiceCapacity, CachedPointsAndFitsFollowEveryChange) {
  TempDir dir("cap-cache");
  Server srv(dir.path + "/data", {"--fit-debounce", "3600"});
  Api api = srv.api();
  auto points = [&](const std::string& campaign) {
    Reply r = api.get("/api/points?campaign=" + campaign);
    EXPECT_EQ(r.status, 200) << r.body;
    return r.j["points"];
  };
  std::vector<json> specs;
  for (int k = 0; k < 5; ++k) specs.push_back(qs_job(0.83 + 0.005 * k, 0, "cc"));
  ASSERT_EQ(api.post("/api/jobs", {{"jobs", specs}}).status, 201);
  EXPECT_EQ(points("cc").size(), 0u);
  EXPECT_EQ(points("cc").size(), 0u);  // now from the cache
  // Each arrival shows at once.
  for (int k = 0; k < 5; ++k) {
    ASSERT_GT(complete_next(api, srv.port(), [&](const json&) { return qs_summary(0.2 * k); }), 0);
    EXPECT_EQ(points("cc").size(), size_t(k + 1)) << "after arrival " << k;
  }
  // A duplicate submitted under another campaign attaches the done job to it.
  EXPECT_EQ(points("other").size(), 0u);
  json dup = qs_job(0.83, 0, "other");
  ASSERT_EQ(api.post("/api/jobs", dup).status, 201);
  EXPECT_EQ(points("other").size(), 1u);
  // The CSV form is cached separately and follows too.
  EXPECT_NE(api.get("/api/points?campaign=other&format=csv").body.find("0.83"), std::string::npos);
  // Fits: a new user fit shows in the listing at once.
  Reply before = api.get("/api/fits?campaign=cc");
  ASSERT_EQ(before.status, 200) << before.body;
  const size_t user_before = before.j["user"].size();
  Reply fit = api.post("/api/fits", {{"model", "jammed_fraction"}, {"campaign", "cc"}});
  ASSERT_TRUE(fit.status == 200 || fit.status == 400) << fit.body;
  if (fit.status == 200) {
    EXPECT_EQ(api.get("/api/fits?campaign=cc").j["user"].size(), user_before + 1);
  }
  // Bad queries are answered, not cached as good ones.
  EXPECT_EQ(api.get("/api/points?campaign=cc&method=md").status, 400);
  EXPECT_EQ(points("cc").size(), 5u);
}

TEST(ServiceCapacity, JsonRepliesAreGzippedCheaplyOrSentPlain) {
  TempDir dir("cap-gzip");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  std::vector<json> specs;
  for (int k = 0; k < 40; ++k) specs.push_back(tiny_job(k, "gz"));
  ASSERT_EQ(api.post("/api/jobs", {{"jobs", specs}}).status, 201);
  httplib::Client cli("127.0.0.1", srv.port());
  cli.set_decompress(false);  // see the bytes as they were sent
  auto gz = cli.Get("/api/jobs?limit=40", {{"Accept-Encoding", "gzip, deflate, br"}});
  ASSERT_TRUE(gz && gz->status == 200);
  EXPECT_EQ(gz->get_header_value("Content-Encoding"), "gzip");
  EXPECT_EQ(gz->get_header_value("Content-Type"), "application/json; charset=utf-8");
  EXPECT_EQ(static_cast<unsigned char>(gz->body[0]), 0x1f);  // gzip magic
  // A client that offers only brotli gets plain JSON (no brotli at its highest quality).
  auto br = cli.Get("/api/jobs?limit=40", {{"Accept-Encoding", "br"}});
  ASSERT_TRUE(br && br->status == 200);
  EXPECT_EQ(br->get_header_value("Content-Encoding"), "");
  EXPECT_TRUE(json::parse(br->body, nullptr, false).is_object());
  // Small replies go out plain; a decompressing client reads the gzipped one as the plain one.
  auto small = cli.Get("/api/health", {{"Accept-Encoding", "gzip"}});
  ASSERT_TRUE(small);
  EXPECT_EQ(small->get_header_value("Content-Encoding"), "");
  httplib::Client reader("127.0.0.1", srv.port());
  auto plain = reader.Get("/api/jobs?limit=40", {{"Accept-Encoding", "gzip"}});
  ASSERT_TRUE(plain && plain->status == 200);
  json j = json::parse(plain->body, nullptr, false);
  ASSERT_TRUE(j.is_object()) << plain->body.substr(0, 100);
  EXPECT_EQ(j["jobs"].size(), 40u);
}

}  // namespace
}  // namespace sj::test
