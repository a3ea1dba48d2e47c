// `shearjam fit` as a real process: exit codes 0/1/2, one-line errors naming the flag or cell,
// and output that is deterministic and identical to the library's JSON for the same points.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/spec/fit_json.hpp"
#include "tests/unit/fit/synthetic.hpp"

namespace sj::fit {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int rc;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

class FitCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sj_fit_cli_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun run(const std::string& args) {
    const std::string cmd = std::string(SJ_BINARY_DIR) + "/worker/shearjam fit " + args + " >" +
                            (dir_ / "out").string() + " 2>" + (dir_ / "err").string();
    const int status = std::system(cmd.c_str());
    return {WEXITSTATUS(status), slurp(dir_ / "out"), slurp(dir_ / "err")};
  }

  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  std::string write_points(const std::string& name, const std::vector<Point>& pts) {
    std::string text = "phi,gamma_dot,mu,N,S,S_err,P,P_err,jammed_fraction,samples\n";
    char line[512];
    for (const Point& p : pts) {
      std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%lld,%.17g,%.17g,%.17g,%.17g,,\n", p.phi,
                    p.gamma_dot, p.mu, p.N, p.S, p.S_err, p.P, p.P_err);
      text += line;
    }
    return write(name, text);
  }

  fs::path dir_;
};

bool one_line(const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; }

TEST_F(FitCli, HelpExitsZero) {
  const CliRun r = run("--help");
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("usage: shearjam fit"), std::string::npos);
}

TEST_F(FitCli, UsageErrorsExitTwoWithOneLineNamingTheFlag) {
  const std::string csv = write_points("p.csv", testing::scaling_points(testing::ScalingTruth{}, 1));
  CliRun r = run(csv);
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("--model"), std::string::npos) << r.err;

  r = run(csv + " --model scaling --case A");
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("--phi-j"), std::string::npos) << r.err;

  r = run(csv + " --model magic");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--model: 'magic'"), std::string::npos) << r.err;

  r = run(csv + " --model jammed_fraction --case B");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--case"), std::string::npos) << r.err;

  r = run(csv + " --model scaling --case B --phi-range 0.9");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--phi-range"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST_F(FitCli, UnreadableDataExitsOneNamingLineAndColumn) {
  const std::string csv = write("bad.csv", "phi,S,S_err\n0.84,1e-3,1e-5\n0.85,oops,1e-5\n");
  CliRun r = run(csv + " --model frictional");
  EXPECT_EQ(r.rc, 1);
  EXPECT_TRUE(one_line(r.err)) << r.err;
  EXPECT_NE(r.err.find("line 3, column S: 'oops' is not a number"), std::string::npos) << r.err;
  r = run((dir_ / "missing.csv").string() + " --model frictional");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
}

TEST_F(FitCli, OutputIsDeterministicAndEqualsTheLibrary) {
  const std::string csv = write_points("p.csv", testing::scaling_points(testing::ScalingTruth{}, 3));
  const CliRun a = run(csv + " --model scaling --case B --gamma-dot-range 1e-6,5e-5");
  const CliRun b = run(csv + " --model scaling --case B --gamma-dot-range 1e-6,5e-5");
  ASSERT_EQ(a.rc, 0) << a.err;
  EXPECT_EQ(a.out, b.out);

  FitOptions o;
  o.model = "scaling";
  o.scaling_case = 'B';
  o.gamma_dot_range = std::make_pair(1e-6, 5e-5);
  const auto api = fit(read_points_csv(csv).value(), o).value();
  EXPECT_TRUE(api.converged) << api.message;
  EXPECT_EQ(a.out, spec::to_json(api).dump(2) + "\n");
  EXPECT_TRUE(nlohmann::json::parse(a.out)["converged"].get<bool>());
}

TEST_F(FitCli, CorrectionsFlagFitsTheCorrectionTerm) {
  testing::ScalingDesign d;
  d.c_S = 0.5, d.c_P = 0.5;
  const std::string csv =
      write_points("c.csv", testing::scaling_points(testing::ScalingTruth{}, d, 801));
  const CliRun r = run(csv + " --model scaling --case B --corrections --no-stability");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["corrections"], true);
  EXPECT_TRUE(j["params"]["c_S"]["value"].is_number());
  EXPECT_TRUE(j["params"]["omega"]["value"].is_number());
  EXPECT_FALSE(j.contains("stability"));
  FitOptions o;
  o.model = "scaling";
  o.scaling_case = 'B';
  o.corrections = true;
  o.stability = false;
  EXPECT_EQ(r.out, spec::to_json(fit(read_points_csv(csv).value(), o).value()).dump(2) + "\n");

  const CliRun w = run(csv + " --model scaling --case B --corrections --omega 1 --no-stability");
  ASSERT_EQ(w.rc, 0) << w.err;
  EXPECT_EQ(nlohmann::json::parse(w.out)["params"]["omega"]["fixed"], true);

  CliRun bad = run(csv + " --model frictional --corrections");
  EXPECT_EQ(bad.rc, 2);
  EXPECT_TRUE(one_line(bad.err)) << bad.err;
  EXPECT_NE(bad.err.find("--corrections"), std::string::npos) << bad.err;
  bad = run(csv + " --model scaling --case B --omega 1");
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.err.find("--omega"), std::string::npos) << bad.err;
}

TEST_F(FitCli, SeedRowsAndEffectiveSamplesReachTheFit) {
  // Four seeds per point; each seed's samples are pairs of one measurement (correlated), so its
  // effective count is half of them.
  const testing::JfTruth t;
  testing::Noise noise(5);
  std::string text = "seed,phi,N,jammed_fraction,samples,samples_effective,protocol\n";
  char line[256];
  for (const Point& p : testing::jf_points(t, 5, 10)) {
    for (int seed = 1; seed <= 4; ++seed) {
      const double f = double(noise.binomial(10, testing::jf_model(t, p.phi, p.N))) / 10;
      std::snprintf(line, sizeof line, "%d,%.17g,%lld,%.17g,20,10,dt=0.01\n", seed, p.phi, p.N, f);
      text += line;
    }
  }
  const std::string csv = write("seeds.csv", text);
  const CliRun r = run(csv + " --model jammed_fraction --bootstrap 20");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["converged"].get<bool>()) << j["message"];
  const std::string msg = j["message"];
  EXPECT_NE(msg.find("with samples_effective independent samples per point"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("seeds resampled within each point"), std::string::npos) << msg;
  EXPECT_EQ(j["errors"], "bootstrap");
  EXPECT_EQ(j["n_points"], 52);  // 4 sizes x 13 phi, each from 4 seed rows
  FitOptions o;
  o.bootstrap = 20;
  EXPECT_EQ(r.out, spec::to_json(fit(parse_points_csv(text).value(), o).value()).dump(2) + "\n");
}

TEST_F(FitCli, DegenerateDataStillPrintsAResult) {
  const std::string csv = write("one.csv", "phi,N,jammed_fraction,samples\n0.84,4000,0.2,10\n0.85,4000,0.9,10\n");
  const CliRun r = run(csv + " --model jammed_fraction");
  EXPECT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["converged"].get<bool>());
  EXPECT_NE(j["message"].get<std::string>().find("cannot determine"), std::string::npos);
}

}  // namespace
}  // namespace sj::fit
