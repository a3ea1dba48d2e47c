// Fits as data, against a real server: each record keeps its request, origin, jobs and points
// fingerprint; automatic and user fits are listed apart; a fit whose points changed is stale; a
// failed automatic fit is shown as failed (and case A says which jammed_fraction fit it used);
// the debounce has a maximum wait; bootstrap fits run as tasks off the HTTP threads.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

// QS jammed fractions of the finite-size-scaling form (phi_J = 0.8425), or SL stresses.
json synthetic_summary(const json& spec) {
  const double phi = spec["phi"], N = spec["N"];
  if (spec["method"] == "qs") {
    const double L = std::sqrt(N * 0.6 / phi);
    const double f = 0.5 * (1 + std::tanh(((phi - 0.8425) * L + 0.01) / 0.05));
    const double jf = std::clamp(f + (spec["seed"].get<int>() % 2 ? 0.02 : -0.02), 0.0, 1.0);
    return {{"S", 1e-4 * f},         {"S_err", 1e-6},        {"P", 1e-3 * f}, {"P_err", 1e-5},
            {"jammed_fraction", jf}, {"jammed_samples", 40}, {"samples", 40}};
  }
  const double g = spec["gamma_dot"];
  const double S = 0.05 * std::pow(g, 0.5) * (1 + 20 * (phi - 0.8425));
  return {{"S", S}, {"S_err", 0.01 * S}, {"P", 4 * S}, {"P_err", 0.04 * S}, {"samples", 20}};
}

json qs_job(double phi, int N, int seed, const std::string& campaign) {
  return {
      {"phi", phi},          {"N", N}, {"method", "qs"}, {"seed", seed}, {"strain_measure", 0.01},
      {"campaign", campaign}};
}

void submit_and_complete(Server& srv, const json& jobs, const std::function<json(const json&)>& f) {
  Api api = srv.api();
  Reply r = api.post("/api/jobs", {{"jobs", jobs}});
  ASSERT_EQ(r.status, 201) << r.body;
  for (size_t i = 0; i < jobs.size(); ++i) ASSERT_GT(complete_next(api, srv.port(), f), 0);
}

json qs_campaign(const std::string& campaign, int seeds) {
  json batch = json::array();
  for (int N : {64, 256, 1024})
    for (int k = 0; k < 7; ++k)
      for (int seed = 0; seed < seeds; ++seed)
        batch.push_back(qs_job(0.830 + 0.004 * k, N, seed, campaign));
  return batch;
}

json find_kind(const json& list, const std::string& kind) {
  for (const auto& f : list)
    if (f["kind"] == kind) return f;
  return nullptr;
}

// Waits until the automatic fit of `kind` exists and differs from `not_id`.
// The newest automatic fit of `kind` other than `not_id` that covers at least `min_jobs` jobs: on
// a loaded machine the debounce may fire while a batch is still completing, and that earlier fit
// of part of the points is not the one a test asks about.
json wait_auto(Api& api, const std::string& campaign, const std::string& kind, int64_t not_id = 0,
               size_t min_jobs = 0) {
  json f;
  const bool found = wait_until(
      [&] {
        f = find_kind(api.get("/api/fits?campaign=" + campaign).j.value("auto", json::array()),
                      kind);
        return f.is_object() && f["id"].get<int64_t>() != not_id &&
               f.value("jobs", json::array()).size() >= min_jobs;
      },
      60);
  EXPECT_TRUE(found) << "no automatic " << kind << " fit other than " << not_id << " covering "
                     << min_jobs << " jobs within 60 s; last seen: " << f.dump();
  return f;
}

TEST(FitRecords, AutomaticAndUserFitsAreKeptApartAndStaleFitsAreMarked) {
  TempDir dir("fitrec");
  Server srv(dir.path + "/data", {"--fit-debounce", "0.3"});
  Api api = srv.api();
  submit_and_complete(srv, qs_campaign("rec", 1), synthetic_summary);
  const json first_auto = wait_auto(api, "rec", "jammed_fraction", 0, 21);
  ASSERT_TRUE(first_auto.is_object());
  EXPECT_EQ(first_auto["origin"], "auto");
  EXPECT_EQ(first_auto["status"], "ok");
  EXPECT_EQ(first_auto["request"]["model"], "jammed_fraction");
  EXPECT_EQ(first_auto["jobs"].size(), 21u);
  EXPECT_EQ(first_auto["fingerprint"].get<std::string>().size(), 16u);
  EXPECT_EQ(first_auto["stale"], false);

  Reply user =
      api.post("/api/fits",
               {{"model", "jammed_fraction"}, {"campaign", "rec"}, {"phi_range", {0.835, 0.86}}});
  ASSERT_EQ(user.status, 200) << user.body;
  EXPECT_EQ(user.j["origin"], "user");
  EXPECT_EQ(user.j["request"]["phi_range"], json({0.835, 0.86}));
  EXPECT_EQ(user.j["jobs"].size(), 15u) << "only the jobs inside its window";
  const int64_t user_id = user.j["id"];

  // A new point inside the user's window: the automatic fit is redone, the user's stays.
  submit_and_complete(srv, json::array({qs_job(0.846, 64, 7, "rec")}), synthetic_summary);
  const json second_auto = wait_auto(api, "rec", "jammed_fraction", first_auto["id"]);
  ASSERT_TRUE(second_auto.is_object());
  EXPECT_EQ(second_auto["jobs"].size(), 22u);
  EXPECT_NE(second_auto["fingerprint"], first_auto["fingerprint"]);
  json fits = api.get("/api/fits?campaign=rec").j;
  ASSERT_EQ(fits["user"].size(), 1u) << fits.dump();
  EXPECT_EQ(fits["user"][0]["id"], user_id);
  EXPECT_EQ(fits["user"][0]["stale"], true) << "its points changed since";
  EXPECT_EQ(find_kind(fits["auto"], "jammed_fraction")["stale"], false);
  EXPECT_EQ(find_kind(fits["auto"], "jammed_fraction")["id"], second_auto["id"]);
  // "fits" keeps its old meaning: the newest of each kind, whoever asked.
  EXPECT_EQ(find_kind(fits["fits"], "jammed_fraction")["id"], second_auto["id"]);
}

TEST(FitRecords, AFailedAutomaticFitIsShownAsFailedAndCaseASaysWhichPhiJItUsed) {
  TempDir dir("fitfail");
  Server srv(dir.path + "/data", {"--fit-debounce", "0.3"});
  Api api = srv.api();
  json batch = qs_campaign("bad", 1);
  const size_t qs_jobs = batch.size(),
               sllod_jobs = 6;  // FSS fits the QS jobs, case A the SLLOD ones
  for (double phi : {0.83, 0.85, 0.87})
    for (double g : {1e-4, 1e-3})
      batch.push_back({{"phi", phi},
                       {"gamma_dot", g},
                       {"N", 64},
                       {"seed", 0},
                       {"strain_measure", 0.5},
                       {"campaign", "bad"}});
  submit_and_complete(srv, batch, synthetic_summary);
  const json jf = wait_auto(api, "bad", "jammed_fraction", 0, qs_jobs);
  ASSERT_TRUE(jf.is_object());
  ASSERT_EQ(jf["status"], "ok") << jf.dump();
  const json a = wait_auto(api, "bad", "scaling/A", 0, sllod_jobs);
  ASSERT_TRUE(a.is_object());
  EXPECT_EQ(a["request"]["phi_J_from"]["fit"], jf["id"]) << a["request"].dump();
  EXPECT_EQ(a["request"]["phi_J_from"]["origin"], "auto");
  EXPECT_EQ(a["request"]["phi_J_used"], jf["result"]["params"]["phi_J"]["value"]);

  // A broken summary (a jammed fraction of 1.5) makes the next automatic fit fail.
  submit_and_complete(srv, json::array({qs_job(0.842, 64, 9, "bad")}), [](const json& s) {
    json out = synthetic_summary(s);
    out["jammed_fraction"] = 1.5;
    return out;
  });
  const json failed = wait_auto(api, "bad", "jammed_fraction", jf["id"]);
  ASSERT_TRUE(failed.is_object());
  EXPECT_EQ(failed["status"], "failed");
  EXPECT_EQ(failed["failed"], true);
  EXPECT_EQ(failed["result"]["converged"], false);
  EXPECT_NE(failed["result"]["message"].get<std::string>().find("jammed_fraction"),
            std::string::npos)
      << failed.dump();
  const json failed_a = wait_auto(api, "bad", "scaling/A", a["id"]);
  ASSERT_TRUE(failed_a.is_object());
  EXPECT_EQ(failed_a["status"], "failed") << "case A must not fall back on the old phi_J";
  EXPECT_FALSE(failed_a["request"].contains("phi_J_used")) << failed_a.dump();
  EXPECT_NE(failed_a["result"]["message"].get<std::string>().find(
                "(id " + std::to_string(failed["id"].get<int64_t>()) + ") did not converge"),
            std::string::npos)
      << failed_a.dump();
  // The list shows the failure, not the older converged fit.
  json fits = api.get("/api/fits?campaign=bad").j;
  EXPECT_EQ(find_kind(fits["auto"], "jammed_fraction")["id"], failed["id"]);
  Reply user_a = api.post("/api/fits", {{"model", "scaling"}, {"case", "A"}, {"campaign", "bad"}});
  EXPECT_EQ(user_a.status, 400);
  EXPECT_EQ(user_a.j["field"], "phi_J") << user_a.body;
}

TEST(FitRecords, AStreamOfCompletionsCannotPostponeRefitsPastTheMaximumWait) {
  TempDir dir("maxwait");
  // Completions arrive every ~0.2 s, far more often than the 2.5 s debounce: without a maximum
  // wait no refit would run until the stream ends.
  Server srv(dir.path + "/data", {"--fit-debounce", "2.5", "--fit-max-wait", "3"});
  Api api = srv.api();
  json batch = json::array();
  for (int i = 0; i < 45; ++i)
    batch.push_back(qs_job(0.830 + 0.001 * (i % 15), 64 << (i / 15), 0, "stream"));
  ASSERT_EQ(api.post("/api/jobs", {{"jobs", batch}}).status, 201);
  ASSERT_EQ(api.get("/api/health").j["fit_rounds"], 0);
  int64_t rounds_during_stream = 0;
  double longest_gap = 0;
  auto last = std::chrono::steady_clock::now();
  for (int i = 0; i < 45; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ASSERT_GT(complete_next(api, srv.port(), synthetic_summary), 0);
    const auto now = std::chrono::steady_clock::now();
    longest_gap = std::max(longest_gap, std::chrono::duration<double>(now - last).count());
    last = now;
    if (i < 44) rounds_during_stream = api.get("/api/health").j["fit_rounds"].get<int64_t>();
  }
  ASSERT_LT(longest_gap, 2.5) << "the stream paused for a whole debounce: the test proves nothing";
  EXPECT_GE(rounds_during_stream, 1) << "no refit while completions kept arriving";
  EXPECT_TRUE(
      find_kind(api.get("/api/fits?campaign=stream").j["auto"], "jammed_fraction").is_object());
}

TEST(FitRecords, BootstrapFitsRunAsTasksWhileTheServerKeepsAnswering) {
  TempDir dir("bootstrap");
  Server srv(dir.path + "/data", {"--fit-debounce", "1000"});
  Api api = srv.api();
  submit_and_complete(srv, qs_campaign("boot", 2), synthetic_summary);
  Reply bad = api.post("/api/fits", {{"model", "jammed_fraction"}, {"bootstrap", -1}});
  EXPECT_EQ(bad.j["field"], "bootstrap");
  EXPECT_EQ(api.get("/api/fit-tasks/987").status, 404);

  Reply queued = api.post(
      "/api/fits", {{"model", "jammed_fraction"}, {"campaign", "boot"}, {"bootstrap", 4000}});
  ASSERT_EQ(queued.status, 202) << queued.body;
  const int64_t task = queued.j["task"];
  EXPECT_EQ(queued.j["poll"], "/api/fit-tasks/" + std::to_string(task));
  // While it runs: health, the job list and a plain fit are answered.
  EXPECT_EQ(api.get("/api/health").status, 200);
  EXPECT_EQ(api.get("/api/jobs?limit=5").status, 200);
  Reply plain = api.post("/api/fits", {{"model", "jammed_fraction"}, {"campaign", "boot"}});
  EXPECT_EQ(plain.status, 200);
  const json during = api.get("/api/fit-tasks/" + std::to_string(task)).j;
  EXPECT_TRUE(during["status"] == "running" || during["status"] == "queued")
      << "the bootstrap finished before the other requests were answered: " << during.dump();

  const json t = wait_fit_task(api, task, 240);
  ASSERT_EQ(t["status"], "done") << t.dump();
  const json& rec = t["fit"];
  EXPECT_EQ(rec["origin"], "user");
  EXPECT_EQ(rec["request"]["bootstrap"], 4000);
  EXPECT_TRUE(rec["result"]["params"]["phi_J"]["bootstrap_stderr"].is_number()) << rec.dump();
  json user = api.get("/api/fits?campaign=boot").j["user"];
  ASSERT_EQ(user.size(), 2u);
  EXPECT_EQ(user[0]["id"], t["fit_id"]) << "newest first";
}

// --auto-bootstrap N: the automatic refit resamples seeds too, and its record says so.
TEST(FitRecords, AutomaticRefitsRunTheBootstrapWhenAsked) {
  TempDir dir("autoboot");
  Server srv(dir.path + "/data", {"--fit-debounce", "0.2", "--auto-bootstrap", "40"});
  Api api = srv.api();
  submit_and_complete(srv, qs_campaign("ab", 2), synthetic_summary);
  const json f = wait_auto(api, "ab", "jammed_fraction");
  ASSERT_TRUE(f.is_object());
  EXPECT_EQ(f["request"]["bootstrap"], 40);
  EXPECT_TRUE(f["result"]["params"]["phi_J"]["bootstrap_stderr"].is_number()) << f.dump();
}

// S and P of one job come from one trajectory: the covariance the workers report reaches the
// scaling fit, which says it used it; without it the fit says so too.
TEST(FitRecords, TheJobsSPCovarianceReachesTheScalingFit) {
  TempDir dir("spcov");
  Server srv(dir.path + "/data", {"--fit-debounce", "1000"});
  Api api = srv.api();
  for (const char* c : {"cov", "nocov"}) {
    json batch = json::array();
    for (double phi : {0.82, 0.83, 0.84, 0.85, 0.86, 0.87})
      for (double g : {1e-4, 1e-3, 1e-2})
        // Another seed per campaign: the same spec would be one (deduplicated) job in both.
        batch.push_back({{"phi", phi},
                         {"gamma_dot", g},
                         {"N", 64},
                         {"seed", c[0] == 'c' ? 0 : 1},
                         {"strain_measure", 0.5},
                         {"campaign", c}});
    const bool with_cov = std::string(c) == "cov";
    submit_and_complete(srv, batch, [with_cov](const json& spec) {
      json s = synthetic_summary(spec);
      if (with_cov) s["S_P_cov"] = 0.8 * s["S_err"].get<double>() * s["P_err"].get<double>();
      return s;
    });
  }
  json point = api.get("/api/points?campaign=cov").j["points"][0];
  EXPECT_NEAR(point["S_P_cov"].get<double>(),
              0.8 * point["S_err"].get<double>() * point["P_err"].get<double>(), 1e-20);
  Reply cov = api.post("/api/fits", {{"model", "scaling"}, {"case", "B"}, {"campaign", "cov"}});
  Reply none = api.post("/api/fits", {{"model", "scaling"}, {"case", "B"}, {"campaign", "nocov"}});
  ASSERT_EQ(cov.status, 200) << cov.body;
  ASSERT_EQ(none.status, 200) << none.body;
  EXPECT_EQ(cov.j["result"]["sp_correlation"], "block_covariance") << cov.j["result"].dump();
  EXPECT_EQ(none.j["result"]["sp_correlation"], "none");
  EXPECT_NE(cov.j["result"]["chi2"], none.j["result"]["chi2"]);
}

}  // namespace
}  // namespace sj::test
