// shearjam-server's command line (CLI11): generated --help, --flag=value, environment fallbacks,
// errors naming the flag, and ISO UTC timestamps on its log lines.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <regex>
#include <string>

#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

TEST(ServerCli, HelpListsEveryFlagAndBadValuesNameTheFlag) {
  TempDir dir("cli-help");
  Process help({bin("server/shearjam-server"), "--help"}, dir.path + "/help.log");
  ASSERT_EQ(help.wait_exit(10), 0) << help.log();
  for (const char* flag : {"--host", "--port", "--data", "--token-file", "--worker-token-file",
                           "--submit-token-file", "--allowed-host", "--insecure", "--http-threads",
                           "--keep-alive-seconds", "--max-body-bytes", "SHEARJAM_PORT"})
    EXPECT_NE(help.log().find(flag), std::string::npos) << flag << " missing from --help";
  Process bad({bin("server/shearjam-server"), "--port", "70000"}, dir.path + "/bad.log");
  EXPECT_EQ(bad.wait_exit(10), 2);
  EXPECT_NE(bad.log().find("--port"), std::string::npos) << bad.log();
  Process unknown({bin("server/shearjam-server"), "--no-such-flag"}, dir.path + "/unknown.log");
  EXPECT_EQ(unknown.wait_exit(10), 2);
  EXPECT_NE(unknown.log().find("--no-such-flag"), std::string::npos) << unknown.log();
}

TEST(ServerCli, EqualsFormAndEnvironmentFallbacks) {
  TempDir dir("cli-env");
  const std::string data = dir.path + "/from-env";
  const std::string port_file = dir.path + "/port";
  // Children inherit the environment; this test sets it only around the fork.
  ::setenv("SHEARJAM_DATA", data.c_str(), 1);
  ::setenv("SHEARJAM_PORT", "0", 1);
  Process srv({bin("server/shearjam-server"), "--port-file=" + port_file, "--lease-seconds=30"},
              dir.path + "/server.log");
  ::unsetenv("SHEARJAM_DATA");
  ::unsetenv("SHEARJAM_PORT");
  ASSERT_TRUE(wait_until([&] { return fs::exists(port_file); }, 20)) << srv.log();
  Api api(std::stoi(slurp(port_file)));
  ASSERT_TRUE(wait_until([&] { return api.get("/api/health").status == 200; }, 20));
  EXPECT_EQ(api.post("/api/jobs", tiny_job(1)).status, 201);
  EXPECT_TRUE(fs::exists(data + "/shearjam.sqlite"));
  // Every line of the log starts with an ISO 8601 UTC time and the program name.
  const std::string log = srv.log();
  const std::regex line(R"(^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z \[shearjam-server\] \w+: )");
  ASSERT_FALSE(log.empty());
  std::istringstream in(log);
  for (std::string l; std::getline(in, l);) EXPECT_TRUE(std::regex_search(l, line)) << l;
}

}  // namespace
}  // namespace sj::test
