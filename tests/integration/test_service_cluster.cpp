// The worker's cluster behaviour against a real server and real worker processes on loopback:
// --max-jobs, --exit-when-idle and --time-limit with their exit statuses, SIGTERM and SIGUSR1
// stopping a job with a checkpoint that another worker resumes, and the provenance of results
// in /api/jobs/{id}, the HDF5 file's /provenance and /api/health.
#include <gtest/gtest.h>

#include "common/h5/h5_layout.hpp"
#include "common/spec/job_spec.hpp"
#include "common/util/build_info.hpp"
#include "server/store/sqlite_job_store.hpp"
#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

std::unique_ptr<Process> worker(const Server& srv, const std::string& log,
                                std::vector<std::string> extra = {}) {
  std::vector<std::string> argv = {bin("worker/shearjam-worker"), "--server", srv.url(),
                                   "--threads", "1", "--heartbeat", "0.2", "--idle-poll", "0.1"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<Process>(argv, log);
}

json job_of(Api& api, int id) { return api.get("/api/jobs/" + std::to_string(id)).j; }
int count_status(Api& api, const std::string& s) {
  return api.get("/api/jobs?status=" + s).j.value("total", -1);
}

// An SL job of 256 disks that runs for tens of seconds: long enough that every stop in these
// tests lands mid-run, whatever the machine's speed.
json long_job(int64_t seed) {
  return {{"phi", 0.85},         {"gamma_dot", 1e-3}, {"N", 256},
          {"seed", seed},        {"strain_transient", 0.02}, {"strain_measure", 40.0},
          {"series_blocks", 400}, {"campaign", "long"}};
}

// A shorter job of 64 disks (1.28 million steps, about 2 s on one core of the 2026 engine),
// long enough to be stopped mid-run: the stop comes a poll (50 ms) after the job shows as
// running, so the job must outlast that by a wide margin on a fast machine too.
json resumable_job(int64_t seed) {
  json j = long_job(seed);
  j["N"] = 64;
  j["strain_measure"] = 64.0;
  j["series_blocks"] = 160;
  return j;
}

TEST(ServiceCluster, MaxJobsExitsZeroAfterThatManyJobs) {
  TempDir dir("maxjobs");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  json batch = json::array();
  for (int seed = 0; seed < 3; ++seed) batch.push_back(tiny_job(seed, "mj"));
  ASSERT_EQ(api.post("/api/jobs", {{"jobs", batch}}).status, 201);
  auto w = worker(srv, dir.path + "/w.log", {"--max-jobs", "2"});
  EXPECT_EQ(w->wait_exit(120), 0) << w->log();
  EXPECT_EQ(count_status(api, "done"), 2);
  EXPECT_EQ(count_status(api, "queued"), 1);
  // One log line per job, with its duration.
  const std::string log = w->log();
  for (int id : {1, 2})
    EXPECT_NE(log.find("job " + std::to_string(id) + " done in "), std::string::npos) << log;
}

TEST(ServiceCluster, ExitWhenIdleExitsZeroOnceTheQueueStaysEmpty) {
  TempDir dir("idle");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", tiny_job(1, "idle")).status, 201);
  auto w = worker(srv, dir.path + "/w.log", {"--exit-when-idle", "0.5"});
  EXPECT_EQ(w->wait_exit(120), 0) << w->log();
  EXPECT_EQ(count_status(api, "done"), 1);
  EXPECT_NE(w->log().find("--exit-when-idle"), std::string::npos) << w->log();
}

TEST(ServiceCluster, TimeLimitChecksPointsHandsBackAndExitsThree) {
  TempDir dir("timelimit");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", long_job(1)).status, 201);
  // The assumed throughput is set high so that the claim's cost filter lets this long job
  // through; no periodic checkpoint, so the one the job has afterwards is the hand-back's.
  auto w = worker(srv, dir.path + "/w.log",
                  {"--time-limit", "3", "--handback-margin", "1", "--checkpoint-interval", "1e6",
                   "--assumed-throughput", "1e12", "--name", "limited"});
  EXPECT_EQ(w->wait_exit(60), 3) << w->log();
  json j = job_of(api, 1);
  EXPECT_EQ(j["status"], "queued") << j.dump();
  EXPECT_TRUE(j.value("checkpoint", false)) << j.dump();
  EXPECT_LT(j.value("progress", 1.0), 1.0);
  EXPECT_NE(w->log().find("released (time_limit)"), std::string::npos) << w->log();
  if (j.contains("handbacks")) {  // a server with the release endpoint: no attempt spent
    EXPECT_EQ(j["handbacks"], 1) << j.dump();
    EXPECT_EQ(j["attempts"], 0) << j.dump();
  }
}

// Whether the server applies the claim filters of docs/service.md (a server from before them
// hands the job out whatever the body says). The probe claims with `body`; a 200 means no filter.
bool server_filters_claims(Api& api, json body) {
  body["worker"] = "probe";
  return api.post("/api/worker/claim", body).status == 204;
}

TEST(ServiceCluster, UnderATimeLimitOnlyJobsThatFitAreClaimed) {
  TempDir dir("fits");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", long_job(2)).status, 201);
  if (!server_filters_claims(api, {{"max_particle_steps", 0}}))
    GTEST_SKIP() << "this server predates max_particle_steps in claims";
  ASSERT_EQ(api.post("/api/jobs", tiny_job(2, "fits")).status, 201);
  // 1000 particle-steps/s x about 30 s x 0.5: the tiny job (16 disks, a few hundred steps) fits,
  // the long one (256 disks, about a million steps) does not and stays queued for another worker.
  auto w = worker(srv, dir.path + "/w.log",
                  {"--time-limit", "30", "--assumed-throughput", "1000", "--exit-when-idle", "0.5"});
  EXPECT_EQ(w->wait_exit(60), 0) << w->log();
  EXPECT_EQ(job_of(api, 2)["status"], "done") << job_of(api, 2).dump();
  const json big = job_of(api, 1);
  EXPECT_EQ(big["status"], "queued") << big.dump();
  EXPECT_EQ(big["attempts"], 0) << big.dump();
}

TEST(ServiceCluster, AWorkerClaimsOnlyJobsOfItsEngineVersion) {
  TempDir dir("engine");
  const std::string data = dir.path + "/data";
  fs::create_directories(data);
  {  // A job submitted under another engine version, written before the server starts.
    server::SqliteStoreOptions so;
    so.path = data + "/shearjam.sqlite";
    so.engine_version = "0.0.1-other";
    server::SqliteJobStore store(so);
    auto parsed = spec::parse_job_spec(tiny_job(9));
    ASSERT_TRUE(parsed);
    server::NewJob j;
    j.key = "other-engine:" + spec::canonical_key(parsed.value());
    j.spec = spec::to_json(parsed.value());
    j.phi = 0.84;
    j.gamma_dot = 1e-2;
    j.N = 16;
    j.method = "sllod";
    j.seed = 9;
    store.submit({j});
  }
  Server srv(data);
  Api api = srv.api();
  if (!server_filters_claims(api, {{"engine_version", spec::engine_version()}}))
    GTEST_SKIP() << "this server predates engine_version in claims";
  ASSERT_EQ(api.post("/api/jobs", tiny_job(9, "engine")).status, 201);  // today's engine
  auto w = worker(srv, dir.path + "/w.log", {"--exit-when-idle", "0.5"});
  EXPECT_EQ(w->wait_exit(60), 0) << w->log();
  EXPECT_EQ(job_of(api, 2)["status"], "done") << job_of(api, 2).dump();
  const json other = job_of(api, 1);
  EXPECT_EQ(other["engine_version"], "0.0.1-other");
  EXPECT_EQ(other["status"], "queued") << other.dump();
  EXPECT_EQ(other["attempts"], 0) << other.dump();
}

TEST(ServiceCluster, TimeLimitEndsAnIdleWorkerWithThree) {
  TempDir dir("timelimit-idle");
  Server srv(dir.path + "/data");
  auto w = worker(srv, dir.path + "/w.log", {"--time-limit", "1"});
  EXPECT_EQ(w->wait_exit(30), 3) << w->log();
}

// Stops worker A with `sig` mid-job, checks the hand-back, lets worker B finish from the
// checkpoint. Returns the finished job record.
json stop_and_resume(const std::string& tag, int sig, int expected_exit) {
  TempDir dir(tag);
  Server srv(dir.path + "/data");
  Api api = srv.api();
  EXPECT_EQ(api.post("/api/jobs", resumable_job(5)).status, 201);
  auto a = worker(srv, dir.path + "/a.log", {"--name", "a", "--checkpoint-interval", "1e6"});
  EXPECT_TRUE(wait_until([&] { return job_of(api, 1)["running"].is_object(); }, 60)) << a->log();
  a->kill(sig);
  EXPECT_EQ(a->wait_exit(30), expected_exit) << a->log();
  json after = job_of(api, 1);
  EXPECT_EQ(after["status"], "queued") << after.dump();
  EXPECT_TRUE(after.value("checkpoint", false)) << after.dump() << a->log();
  EXPECT_LT(after.value("progress", 1.0), 1.0) << "finished before the signal; lengthen the job";
  EXPECT_NE(a->log().find("released (signal)"), std::string::npos) << a->log();
  if (after.contains("handbacks")) {
    EXPECT_EQ(after["handbacks"], 1) << after.dump();
  }
  auto b = worker(srv, dir.path + "/b.log", {"--name", "b", "--once"});
  EXPECT_EQ(b->wait_exit(120), 0) << b->log();
  json done = job_of(api, 1);
  EXPECT_EQ(done["status"], "done") << done.dump();
  EXPECT_EQ(done["worker"], "b");
  EXPECT_NE(b->log().find("resuming from its checkpoint"), std::string::npos) << b->log();
  if (done.contains("handbacks")) {
    EXPECT_EQ(done["attempts"], 1) << "the hand-back spent no attempt: " << done.dump();
  }
  return done;
}

TEST(ServiceCluster, SigtermChecksPointsHandsBackAndExitsZeroThenAnotherWorkerResumes) {
  json done = stop_and_resume("sigterm-resume", SIGTERM, 0);
  EXPECT_EQ(done["result"]["provenance"]["resumes"], 1) << done.dump();
  EXPECT_EQ(done["result"]["provenance"]["worker"], "b") << done.dump();
}

TEST(ServiceCluster, Sigusr1IsTheWallTimeWarningAndExitsThree) {
  json done = stop_and_resume("sigusr1-resume", SIGUSR1, 3);
  EXPECT_EQ(done["result"]["provenance"]["resumes"], 1) << done.dump();
}

TEST(ServiceCluster, ProvenanceInTheJobRecordTheHdf5FileAndHealth) {
  TempDir dir("provenance");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", tiny_job(3, "prov")).status, 201);
  auto w = worker(srv, dir.path + "/w.log", {"--name", "prov-worker", "--once"});
  ASSERT_EQ(w->wait_exit(120), 0) << w->log();
  const json p = job_of(api, 1)["result"]["provenance"];
  ASSERT_TRUE(p.is_object()) << job_of(api, 1).dump();
  EXPECT_EQ(p["git_revision"], build::kGitRevision);
  EXPECT_EQ(p["build_type"], build::kBuildType);
  EXPECT_EQ(p["build_flags"], build::kBuildFlags);
  EXPECT_EQ(p["compiler"], build::kCompiler);
  EXPECT_FALSE(p["host"].get<std::string>().empty());
  EXPECT_EQ(p["threads"], 1);
  EXPECT_EQ(p["worker"], "prov-worker");
  EXPECT_EQ(p["resumes"], 0);
  // ISO 8601 UTC with milliseconds; same-format strings order as times.
  const std::string started = p["started"], finished = p["finished"];
  EXPECT_EQ(started.size(), 24u) << started;
  EXPECT_EQ(started.back(), 'Z');
  EXPECT_LE(started, finished);

  Reply h5 = api.get("/api/jobs/1/result.h5");
  ASSERT_EQ(h5.status, 200);
  const std::string file = dir.path + "/result.h5";
  std::ofstream(file, std::ios::binary) << h5.body;
  const auto hp = h5::read_provenance(file);
  ASSERT_TRUE(hp.has_value());
  EXPECT_EQ(hp->git_revision, p["git_revision"]);
  EXPECT_EQ(hp->build_flags, p["build_flags"]);
  EXPECT_EQ(hp->compiler, p["compiler"]);
  EXPECT_EQ(hp->host, p["host"]);
  EXPECT_EQ(hp->worker, "prov-worker");
  EXPECT_EQ(hp->threads, 1);
  EXPECT_EQ(hp->started, started);
  EXPECT_EQ(hp->finished, finished);
  EXPECT_EQ(hp->resumes, 0);

  const json b = api.get("/api/health").j["build"];
  EXPECT_EQ(b["git_revision"], build::kGitRevision);
  EXPECT_EQ(b["build_type"], build::kBuildType);
  EXPECT_EQ(b["compiler"], build::kCompiler);
  EXPECT_EQ(b["engine_version"], api.get("/api/health").j["engine_version"]);
}

TEST(ServiceCluster, ThreadsDefaultFromTheAllocation) {
  TempDir dir("threads");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", tiny_job(4, "thr")).status, 201);
  // No --threads: OMP_NUM_THREADS (below SLURM_CPUS_PER_TASK, above the cgroup) decides.
  ::setenv("OMP_NUM_THREADS", "2", 1);
  ::unsetenv("SLURM_CPUS_PER_TASK");
  ::unsetenv("SHEARJAM_THREADS");
  auto w = std::make_unique<Process>(
      std::vector<std::string>{bin("worker/shearjam-worker"), "--server", srv.url(), "--once"},
      dir.path + "/w.log");
  ::unsetenv("OMP_NUM_THREADS");
  ASSERT_EQ(w->wait_exit(120), 0) << w->log();
  EXPECT_NE(w->log().find("2 threads (from OMP_NUM_THREADS)"), std::string::npos) << w->log();
  // The provenance records the threads that ran: 16 disks run on one (engine_threads).
  EXPECT_EQ(job_of(api, 1)["result"]["provenance"]["threads"], 1);
}

TEST(ServiceCluster, BadWorkerFlagsExitTwoNamingTheFlag) {
  TempDir dir("flags");
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  } cases[] = {
      {{"--server", "http://127.0.0.1:1", "--max-jobs", "-1"}, "--max-jobs"},
      {{"--server", "http://127.0.0.1:1", "--time-limit", "soon"}, "--time-limit"},
      {{"--server", "http://127.0.0.1:1", "--exit-when-idle=nan"}, "--exit-when-idle"},
      {{"--server", "http://127.0.0.1:1", "--handback-margin", "5"}, "--handback-margin: needs --time-limit"},
      {{"--server", "http://127.0.0.1:1", "--time-limit", "5", "--handback-margin", "9"}, "--handback-margin"},
      {{"--server=http://127.0.0.1:1", "--threads=0"}, "--threads"},
      {{"--max-jobs", "1"}, "--server: is required"},
      {{"--server", "ftp://127.0.0.1:1"}, "--server: not a usable URL"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv = {bin("worker/shearjam-worker")};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    Process p(argv, dir.path + "/p.log");
    EXPECT_EQ(p.wait_exit(20), 2) << c.needle << ": " << p.log();
    const std::string log = p.log();
    EXPECT_NE(log.find(c.needle), std::string::npos) << log;
    EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  }
}

}  // namespace
}  // namespace sj::test
