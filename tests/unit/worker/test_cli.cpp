// The command-line conventions (worker/cli/cli.hpp) on a real CLI::App: both value spellings,
// environment fallbacks below the command line, and one stderr line naming the option with
// exit status 2 for every kind of usage error.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <string>
#include <vector>

#include "worker/cli/cli.hpp"

namespace sj::worker {
namespace {

struct Parsed {
  std::optional<int> code;
  std::string err, out;
  std::string server;
  int threads = 0;
  double x = 0;
};

Parsed parse(std::vector<std::string> args) {
  CLI::App app("test", "prog sub");
  cli::configure(app);
  Parsed p;
  app.add_option("--server", p.server)->envname("SJ_TEST_SERVER");
  app.add_option("--threads", p.threads)->check(CLI::Range(1, 64));
  app.add_option("--x", p.x)->check(cli::finite_number());
  args.insert(args.begin(), "sub");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  p.code = cli::parse(app, int(argv.size()), argv.data());
  p.out = testing::internal::GetCapturedStdout();
  p.err = testing::internal::GetCapturedStderr();
  return p;
}

bool one_line(const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; }

TEST(Cli, BothValueSpellings) {
  Parsed a = parse({"--server", "http://h:1", "--threads=3", "--x", "-2.5"});
  EXPECT_FALSE(a.code) << a.err;
  EXPECT_EQ(a.server, "http://h:1");
  EXPECT_EQ(a.threads, 3);
  EXPECT_EQ(a.x, -2.5);
  Parsed b = parse({"--server=http://h:2"});
  EXPECT_EQ(b.server, "http://h:2");
}

TEST(Cli, EnvironmentIsTheFallbackNotTheOverride) {
  ::setenv("SJ_TEST_SERVER", "http://env:9", 1);
  EXPECT_EQ(parse({}).server, "http://env:9");
  EXPECT_EQ(parse({"--server", "http://flag:1"}).server, "http://flag:1");
  ::unsetenv("SJ_TEST_SERVER");
  EXPECT_EQ(parse({}).server, "");
}

TEST(Cli, UsageErrorsAreOneLineNamingTheOptionWithExitTwo) {
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  } cases[] = {
      {{"--server"}, "--server: needs a value"},
      {{"--server", "a", "--server", "b"}, "--server: given more than once"},
      {{"--frobnicate", "3"}, "--frobnicate: unknown option"},
      {{"--frobnicate=3"}, "--frobnicate: unknown option"},
      {{"--threads", "0"}, "--threads"},
      {{"--threads", "many"}, "--threads"},
      {{"--x", "nan"}, "--x"},
      {{"--x", "1e999"}, "--x"},
      {{"stray"}, "unexpected argument 'stray'"},
  };
  for (const Case& c : cases) {
    Parsed p = parse(c.args);
    ASSERT_TRUE(p.code) << c.needle;
    EXPECT_EQ(*p.code, 2) << c.needle;
    EXPECT_TRUE(one_line(p.err)) << p.err;
    EXPECT_NE(p.err.find("prog sub: " + c.needle), std::string::npos) << p.err;
  }
}

TEST(Cli, HelpIsGeneratedOnStdoutWithExitZero) {
  Parsed p = parse({"--help"});
  ASSERT_TRUE(p.code);
  EXPECT_EQ(*p.code, 0);
  EXPECT_NE(p.out.find("usage: prog sub"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("--threads"), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("SJ_TEST_SERVER"), std::string::npos) << p.out;  // the fallback is shown
  EXPECT_TRUE(p.err.empty());
}

}  // namespace
}  // namespace sj::worker
