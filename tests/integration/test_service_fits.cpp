// Fits in the server: points completed through the real worker protocol (synthetic summaries,
// no engine), automatic debounced refits, case A taking phi_J from the jammed_fraction fit, and
// POST /api/fits agreeing exactly with `shearjam fit` on the exported POINTS.csv.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

// Claims the next job and completes it with `summary` as a worker would.
void complete_next(Api& api, int port, const json& summary) {
  Reply c = api.post("/api/worker/claim", {{"worker", "synthetic"}});
  ASSERT_EQ(c.status, 200) << c.body;
  const std::string id = std::to_string(c.j["id"].get<int>());
  httplib::Client cli("127.0.0.1", port);
  httplib::Headers h = {{"X-Lease", c.j["lease"].get<std::string>()}};
  auto put =
      cli.Put("/api/worker/jobs/" + id + "/result", h, "not really hdf5", "application/x-hdf5");
  ASSERT_TRUE(put && put->status == 204);
  auto done =
      cli.Post("/api/worker/jobs/" + id + "/complete", h,
               json{{"summary", summary}, {"series", json::array()}}.dump(), "application/json");
  ASSERT_TRUE(done && done->status == 200) << (done ? done->body : "no answer");
}

std::string run_cli(const std::string& args) {
  std::string out;
  FILE* p = popen((bin("worker/shearjam") + " " + args + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

struct FitCampaign : ::testing::Test {
  TempDir dir{"fits"};
  std::unique_ptr<Server> srv;
  void SetUp() override {
    srv = std::make_unique<Server>(dir.path + "/data",
                                   std::vector<std::string>{"--fit-debounce", "0.2"});
    Api api = srv->api();
    // QS jammed fractions following the finite-size-scaling form, two seeds per point.
    json batch = json::array();
    std::vector<json> summaries;
    for (int N : {64, 256, 1024}) {
      for (int k = 0; k < 7; ++k) {
        const double phi = 0.830 + 0.004 * k;
        const double L = std::sqrt(N * 0.6 / phi);
        const double f = 0.5 * (1 + std::tanh(((phi - 0.8425) * L + 0.01) / 0.05));
        for (int seed = 0; seed < 2; ++seed) {
          batch.push_back({{"phi", phi},
                           {"N", N},
                           {"method", "qs"},
                           {"seed", seed},
                           {"strain_measure", 0.01},
                           {"campaign", "fitc"}});
          const double jf = std::clamp(f + (seed ? 0.02 : -0.02), 0.0, 1.0);
          summaries.push_back({{"S", 1e-4 * f},
                               {"S_err", 1e-6},
                               {"P", 1e-3 * f},
                               {"P_err", 1e-5},
                               {"jammed_fraction", jf},
                               {"jammed_samples", 40},
                               {"samples", 40}});
        }
      }
    }
    ASSERT_EQ(api.post("/api/jobs", {{"jobs", batch}}).status, 201);
    for (const auto& s : summaries) complete_next(api, srv->port(), s);
  }
};

TEST_F(FitCampaign, NewPointsAreRefittedAutomatically) {
  Api api = srv->api();
  json fits;
  ASSERT_TRUE(wait_until(
      [&] {
        fits = api.get("/api/fits?campaign=fitc").j;
        return fits.is_object() && !fits["fits"].empty();
      },
      60))
      << fits.dump();
  const json& f = fits["fits"][0];
  EXPECT_EQ(f["kind"], "jammed_fraction");
  EXPECT_EQ(f["result"]["n_points"], 21);
  EXPECT_TRUE(f["result"]["params"].contains("phi_J"));
  EXPECT_GT(f["computed"].get<double>(), 0);
  EXPECT_EQ(f["points"].size(), 21u);
}

TEST_F(FitCampaign, PostedFitEqualsTheCliOnTheExportedCsv) {
  Api api = srv->api();
  Reply posted = api.post("/api/fits", {{"model", "jammed_fraction"}, {"campaign", "fitc"}});
  ASSERT_EQ(posted.status, 200) << posted.body;
  Reply csv = api.get("/api/points?campaign=fitc&method=qs&mu=0&format=csv");
  ASSERT_EQ(csv.status, 200);
  const std::string path = dir.path + "/points.csv";
  std::ofstream(path) << csv.body;
  ASSERT_TRUE(fs::exists(bin("worker/shearjam"))) << "build the shearjam target first";
  const std::string out = run_cli("fit " + path + " --model jammed_fraction");
  json cli = json::parse(out, nullptr, false);
  ASSERT_TRUE(cli.is_object()) << "shearjam fit printed no JSON: " << out << "\n" << csv.body;
  const json& server = posted.j["result"];
  for (const char* k :
       {"model", "params", "covariance", "chi2_dof", "n_points", "window", "converged"})
    EXPECT_EQ(server[k], cli[k]) << k << "\nserver: " << server.dump() << "\ncli: " << cli.dump();
}

TEST_F(FitCampaign, CaseATakesPhiJFromTheLatestJammedFractionFit) {
  Api api = srv->api();
  Reply none = api.post("/api/fits", {{"model", "scaling"}, {"case", "A"}, {"campaign", "other"}});
  EXPECT_EQ(none.status, 400);
  EXPECT_EQ(none.j["field"], "phi_J") << none.body;
  Reply jf = api.post("/api/fits", {{"model", "jammed_fraction"}, {"campaign", "fitc"}});
  ASSERT_EQ(jf.status, 200);
  Reply a = api.post("/api/fits", {{"model", "scaling"}, {"case", "A"}, {"campaign", "fitc"}});
  // No SL points in this campaign: the fit itself may refuse, but never with a phi_J complaint.
  if (a.status == 200) {
    EXPECT_EQ(a.j["request"]["phi_J_used"], jf.j["result"]["params"]["phi_J"]["value"]);
  } else {
    EXPECT_NE(a.j.value("field", ""), "phi_J") << a.body;
  }
  EXPECT_EQ(api.post("/api/fits", {{"campaign", "fitc"}}).j["field"], "model");
  EXPECT_EQ(api.post("/api/fits", {{"model", "cubic"}}).j["field"], "model");
  EXPECT_EQ(api.post("/api/fits", {{"model", "scaling"}, {"phi_range", {0.9, 0.8}}}).j["field"],
            "phi_range");
}

// Seeds are the resampling unit of the bootstrap, and the finite-size-scaling likelihood counts the
// effective samples: the server's bootstrap fit equals `shearjam fit` on the per-seed CSV, and its
// error is larger than what the raw sample count gives.
TEST(FitSeeds, BootstrapOverSeedsAndEffectiveSamplesAgreeWithTheCli) {
  TempDir dir("fitseeds");
  Server srv(dir.path + "/data", {"--fit-debounce", "1000"});
  Api api = srv.api();
  json batch = json::array();
  for (int N : {64, 256, 1024})
    for (int k = 0; k < 7; ++k)
      for (int seed = 0; seed < 3; ++seed)
        batch.push_back({{"phi", 0.830 + 0.004 * k},
                         {"N", N},
                         {"method", "qs"},
                         {"seed", seed},
                         {"strain_measure", 0.01},
                         {"campaign", "seeds"}});
  ASSERT_EQ(api.post("/api/jobs", {{"jobs", batch}}).status, 201);
  for (size_t i = 0; i < batch.size(); ++i) {
    ASSERT_GT(
        complete_next(api, srv.port(),
                      [](const json& spec) {
                        const double phi = spec["phi"], N = spec["N"];
                        const int seed = spec["seed"];
                        const double L = std::sqrt(N * 0.6 / phi);
                        const double f = 0.5 * (1 + std::tanh(((phi - 0.8425) * L + 0.01) / 0.05));
                        const double jf = std::clamp(f + 0.03 * (seed - 1), 0.0, 1.0);
                        // 40 states per seed, correlated: worth 10 independent ones.
                        return json{{"S", 1e-4 * f},         {"S_err", 1e-6},
                                    {"P", 1e-3 * f},         {"P_err", 1e-5},
                                    {"jammed_fraction", jf}, {"jammed_samples", 40},
                                    {"samples", 40},         {"jammed_samples_effective", 10}};
                      }),
        0);
  }
  Reply queued = api.post(
      "/api/fits", {{"model", "jammed_fraction"}, {"campaign", "seeds"}, {"bootstrap", 200}});
  ASSERT_EQ(queued.status, 202) << queued.body;
  const json task = wait_fit_task(api, queued.j["task"], 240);
  ASSERT_EQ(task["status"], "done") << task.dump();
  const json& server = task["fit"]["result"];
  const std::string protocol = task["fit"]["protocol"];

  const std::string seeds_csv = dir.path + "/seeds.csv";
  std::ofstream(seeds_csv) << api.get(
                                     "/api/points?campaign=seeds&method=qs&mu=0&format=csv&per=seed"
                                     "&protocol=" +
                                     protocol)
                                  .body;
  json cli = json::parse(run_cli("fit " + seeds_csv + " --model jammed_fraction --bootstrap 200"),
                         nullptr, false);
  ASSERT_TRUE(cli.is_object()) << slurp(seeds_csv);
  for (const char* k : {"params", "chi2_dof", "n_points", "converged"})
    EXPECT_EQ(server[k], cli[k]) << k << "\nserver: " << server.dump() << "\ncli: " << cli.dump();
  ASSERT_TRUE(server["params"]["phi_J"]["bootstrap_stderr"].is_number());

  // The same points without the effective counts: 40 independent samples per seed, smaller error.
  std::string csv = api.get("/api/points?campaign=seeds&method=qs&mu=0&format=csv").body;
  std::istringstream in(csv);
  std::string stripped, line;
  size_t drop = std::string::npos;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (drop == std::string::npos)
      drop = size_t(std::find(cells.begin(), cells.end(), "samples_effective") - cells.begin());
    ASSERT_LT(drop, cells.size()) << line;
    cells.erase(cells.begin() + long(drop));
    for (size_t i = 0; i < cells.size(); ++i) stripped += (i ? "," : "") + cells[i];
    stripped += "\n";
  }
  const std::string raw_csv = dir.path + "/raw.csv";
  std::ofstream(raw_csv) << stripped;
  json raw = json::parse(run_cli("fit " + raw_csv + " --model jammed_fraction"), nullptr, false);
  ASSERT_TRUE(raw.is_object()) << stripped;
  EXPECT_GT(server["params"]["phi_J"]["stderr"].get<double>(),
            1.5 * raw["params"]["phi_J"]["stderr"].get<double>())
      << "a quarter of the samples independent should widen the error (about 2x)";
}

}  // namespace
}  // namespace sj::test
