// Who may change state on a real shearjam-server: a non-loopback bind needs a token for every
// route (or --insecure); Origin checks refuse cross-site requests and, on routes without a
// token, Host checks refuse DNS-rebound ones;
// separate worker and submit tokens open only their routes, the admin token all; no token ever
// reaches the log.
#include <gtest/gtest.h>

#include <string>

#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text << "\n";
  return path;
}

// The exit status of a server that should refuse to start (or -1 if it stayed up).
int start_status(const std::string& data, const std::vector<std::string>& extra, std::string* log) {
  std::vector<std::string> argv = {bin("server/shearjam-server"), "--port", "0", "--data", data};
  argv.insert(argv.end(), extra.begin(), extra.end());
  fs::create_directories(data);
  Process p(argv, data + "/refused.log");
  const int rc = p.wait_exit(10);
  *log = p.log();
  return rc;
}

TEST(ServiceSecurity, ANonLoopbackBindNeedsATokenForEveryRouteOrInsecure) {
  TempDir dir("sec-bind");
  const std::string admin = write_file(dir.path + "/admin", "admin-secret-1");
  const std::string worker = write_file(dir.path + "/worker", "worker-secret-1");
  std::string log;
  EXPECT_EQ(start_status(dir.path + "/a", {"--host", "0.0.0.0"}, &log), 2) << log;
  EXPECT_NE(log.find("refusing to listen on 0.0.0.0"), std::string::npos) << log;
  // A worker token alone leaves submission open: still refused.
  EXPECT_EQ(start_status(dir.path + "/b", {"--host", "0.0.0.0", "--worker-token-file", worker}, &log), 2)
      << log;
  // With the admin token, or with --insecure, it starts.
  Server with_token(dir.path + "/c", {"--host", "0.0.0.0", "--token-file", admin});
  EXPECT_EQ(with_token.api().get("/api/health").status, 200);
  Server insecure(dir.path + "/d", {"--host", "0.0.0.0", "--insecure"});
  EXPECT_EQ(insecure.api().post("/api/jobs", tiny_job(1)).status, 201);
}

TEST(ServiceSecurity, ForeignHostsAndCrossSiteOriginsCannotChangeState) {
  TempDir dir("sec-host");
  Server srv(dir.path + "/data", {"--allowed-host", "shearjam.lab"});
  httplib::Client cli("127.0.0.1", srv.port());
  const std::string self = "127.0.0.1:" + std::to_string(srv.port());
  auto submit = [&](const httplib::Headers& h) {
    auto r = cli.Post("/api/jobs", h, tiny_job(1).dump(), "application/json");
    return r ? std::make_pair(r->status, json::parse(r->body, nullptr, false)) : std::make_pair(0, json());
  };
  // DNS rebinding: a page on rebind.example whose name now points at 127.0.0.1.
  auto rebound = submit({{"Host", "rebind.example:" + std::to_string(srv.port())},
                         {"Origin", "http://rebind.example:" + std::to_string(srv.port())}});
  EXPECT_EQ(rebound.first, 403);
  EXPECT_EQ(rebound.second["field"], "Host");
  // A page on another site posting to the right host.
  auto cross = submit({{"Origin", "http://evil.example"}});
  EXPECT_EQ(cross.first, 403);
  EXPECT_EQ(cross.second["field"], "Origin");
  EXPECT_EQ(submit({{"Origin", "null"}}).first, 403);
  // Claims (which would burn attempts) are guarded the same way.
  auto claim = cli.Post("/api/worker/claim", {{"Origin", "http://evil.example"}},
                        R"({"worker":"page"})", "application/json");
  ASSERT_TRUE(claim);
  EXPECT_EQ(claim->status, 403);
  // Reads stay open; nothing was stored by the refused calls.
  Reply jobs = srv.api().get("/api/jobs");
  EXPECT_EQ(jobs.j["total"], 0);
  // The dashboard's own requests (same origin), plain clients (no Origin), localhost names, IP
  // literals and --allowed-host names pass.
  EXPECT_EQ(submit({{"Origin", "http://" + self}}).first, 201);
  EXPECT_EQ(submit({}).first, 201);
  EXPECT_EQ(submit({{"Host", "localhost:" + std::to_string(srv.port())}}).first, 201);
  EXPECT_EQ(submit({{"Host", "10.1.2.3:8080"}}).first, 201);
  EXPECT_EQ(submit({{"Host", "[::1]:8080"}}).first, 201);
  EXPECT_EQ(submit({{"Host", "shearjam.lab"}, {"Origin", "https://shearjam.lab"}}).first, 201);
}

TEST(ServiceSecurity, WorkerAndSubmitTokensOpenOnlyTheirRoutesAndNoneIsLogged) {
  TempDir dir("sec-tokens");
  const std::string admin = "admin-7f3e9c", worker = "worker-2b8d41", submit = "submit-c05a17";
  Server srv(dir.path + "/data",
             {"--token-file", write_file(dir.path + "/a", admin), "--worker-token-file",
              write_file(dir.path + "/w", worker), "--submit-token-file",
              write_file(dir.path + "/s", submit), "--log"});
  auto status = [&](const std::string& token, const std::string& route, const json& body) {
    Api api = srv.api(token);
    return api.post(route, body).status;
  };
  const json claim = {{"worker", "w1"}};
  EXPECT_EQ(status("", "/api/jobs", tiny_job(1)), 401);
  EXPECT_EQ(status(worker, "/api/jobs", tiny_job(1)), 401);
  EXPECT_EQ(status(submit, "/api/jobs", tiny_job(1)), 201);
  EXPECT_EQ(status(admin, "/api/jobs", tiny_job(2)), 201);
  EXPECT_EQ(status("", "/api/worker/claim", claim), 401);
  EXPECT_EQ(status(submit, "/api/worker/claim", claim), 401);
  EXPECT_EQ(status(worker, "/api/worker/claim", claim), 200);
  EXPECT_EQ(status(admin, "/api/worker/claim", claim), 200);
  EXPECT_EQ(status(worker, "/api/jobs/1/cancel", json::object()), 401);
  EXPECT_EQ(status("wrong-token", "/api/jobs/1/cancel", json::object()), 401);
  Reply r = srv.api("").post("/api/jobs/1/cancel", json::object());
  EXPECT_EQ(r.j["field"], "Authorization");
  EXPECT_EQ(srv.api().get("/api/jobs").status, 200);  // reads need no token
  // Where a token guards the route it is the proof: workers may use any name for the server
  // (a cluster's service name); a cross-site Origin is refused all the same.
  httplib::Client cli("127.0.0.1", srv.port());
  auto named = cli.Post("/api/jobs", {{"Authorization", "Bearer " + submit}, {"Host", "jam.cluster.local"}},
                        tiny_job(9).dump(), "application/json");
  ASSERT_TRUE(named);
  EXPECT_EQ(named->status, 201) << named->body;
  auto cross = cli.Post("/api/jobs", {{"Authorization", "Bearer " + submit}, {"Origin", "http://evil.example"}},
                        tiny_job(10).dump(), "application/json");
  ASSERT_TRUE(cross);
  EXPECT_EQ(cross->status, 403) << cross->body;
  // A real worker with the worker token runs a job to the end.
  ASSERT_EQ(status(submit, "/api/jobs", tiny_job(3)), 201);
  Process w({bin("worker/shearjam-worker"), "--server", srv.url(), "--token-file", dir.path + "/w",
             "--once", "--threads", "1"},
            dir.path + "/worker.log");
  EXPECT_EQ(w.wait_exit(120), 0) << w.log();
  const std::string log = srv.process().log();
  EXPECT_NE(log.find("POST /api/worker/claim"), std::string::npos) << log;  // --log works
  for (const auto& secret : {admin, worker, submit})
    EXPECT_EQ(log.find(secret), std::string::npos) << secret << " in the server log";
}

}  // namespace
}  // namespace sj::test
