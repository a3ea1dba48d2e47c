// Hostile request bodies against a real shearjam-server: bodies nested far deeper than any
// request needs are refused before parsing (they used to overflow the parser's stack and kill the
// server), and wrong field types answer 400, not 500. After each, the server still answers.
#include <gtest/gtest.h>

#include <string>

#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

std::string nested(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

TEST(ServiceInput, DeeplyNestedBodiesAreRefusedAndTheServerStaysUp) {
  TempDir dir("input-depth");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  for (const char* route : {"/api/worker/claim", "/api/jobs", "/api/fits"}) {
    Reply r = api.post_raw(route, nested(300000));
    EXPECT_EQ(r.status, 400) << route << ": " << r.body.substr(0, 200);
    EXPECT_NE(r.body.find("deeper than 64"), std::string::npos) << route << ": " << r.body.substr(0, 200);
    EXPECT_EQ(api.get("/api/health").status, 200) << "after " << route;
  }
  // At the limit the body parses (and is then judged on its content), one past it is refused.
  EXPECT_EQ(api.post_raw("/api/jobs", nested(64)).status, 400);
  EXPECT_EQ(api.post_raw("/api/jobs", nested(64)).j["error"].get<std::string>().find("deeper"),
            std::string::npos);
  EXPECT_NE(api.post_raw("/api/jobs", nested(65)).j["error"].get<std::string>().find("deeper"),
            std::string::npos);
  // Brackets inside strings do not count.
  Reply s = api.post("/api/jobs", json{{"phi", 0.8}, {"N", 16}, {"gamma_dot", 1e-3},
                                       {"campaign", std::string(100, '[')}});
  EXPECT_EQ(s.status, 400);
  EXPECT_EQ(s.j["field"], "campaign") << s.body;
}

TEST(ServiceInput, WrongTypesOnWorkerRoutesAre400) {
  TempDir dir("input-types");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  Reply r = api.post("/api/worker/claim", json{{"worker", 42}});
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(api.get("/api/health").status, 200);
}

}  // namespace
}  // namespace sj::test
