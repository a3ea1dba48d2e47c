// SqliteJobStore against a real SQLite file with injected clocks: dedupe, campaigns, the lease
// life cycle (claim, heartbeat, expiry, attempts cap, cancel, stale holders), migrations, and the
// exactly-once rules: idempotent complete, the outage grace, monotonic expiry, hand-backs that
// spend no attempt, priority, claim filters and requeue.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <thread>

#include "server/store/sqlite.hpp"
#include "server/store/sqlite_job_store.hpp"

namespace sj::server {
namespace {

using nlohmann::json;

struct StoreFixture : ::testing::Test {
  std::string dir;
  double clock = 1000.0;      // the monotonic clock leases expire by
  double wall_offset = 0;     // the wall clock is clock + wall_offset (stepped by tests)
  std::unique_ptr<SqliteJobStore> store;

  void SetUp() override {
    dir = (std::filesystem::temp_directory_path() /
           ("sj-store-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name()))
              .string();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    open();
  }
  void TearDown() override {
    store.reset();
    std::filesystem::remove_all(dir);
  }
  void open(int64_t max_attempts = 2, int64_t max_handbacks = 20) {
    SqliteStoreOptions o;
    o.path = dir + "/db.sqlite";
    o.lease_seconds = 10;
    o.max_attempts = max_attempts;
    o.max_handbacks = max_handbacks;
    o.clock = [this] { return clock + wall_offset; };
    o.steady = [this] { return clock; };
    store = std::make_unique<SqliteJobStore>(o);
  }
};

// Appends instead of `"k" + std::to_string(i)`, which trips GCC 12's -Wrestrict false positive.
std::string name(const char* prefix, int i) {
  std::string s = prefix;
  s += std::to_string(i);
  return s;
}

NewJob job(const std::string& key, const std::string& campaign = "", double phi = 0.84,
           int64_t seed = 0) {
  NewJob j;
  j.key = key;
  j.spec = {{"phi", phi}, {"seed", seed}};
  j.campaign = campaign;
  j.phi = phi;
  j.gamma_dot = 1e-4;
  j.N = 16;
  j.method = "sllod";
  j.seed = seed;
  return j;
}

TEST_F(StoreFixture, FreshFileIsMigratedToTheCurrentSchema) {
  EXPECT_EQ(store->schema_version(), 4);
}

// A database written by the schema-1 server (jobs without engine_version, fits without origin):
// reopening stamps the running engine's version on its jobs and sorts its fits by origin.
TEST_F(StoreFixture, SchemaOneRowsGetTheCurrentEngineVersionAndAFitOrigin) {
  store.reset();
  const std::string path = dir + "/v1.sqlite";
  {
    Db db(path, 1000);
    db.exec(R"sql(
CREATE TABLE jobs (id INTEGER PRIMARY KEY, key TEXT NOT NULL UNIQUE, spec TEXT NOT NULL,
  phi REAL NOT NULL, gamma_dot REAL NOT NULL, mu REAL NOT NULL, n INTEGER NOT NULL,
  method TEXT NOT NULL, seed INTEGER NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('queued','running','done','failed','cancelled')),
  attempts INTEGER NOT NULL DEFAULT 0, worker TEXT, lease_token TEXT, lease_expires REAL,
  progress REAL NOT NULL DEFAULT 0, running TEXT, summary TEXT, error TEXT,
  created REAL NOT NULL, updated REAL NOT NULL, finished REAL) STRICT;
CREATE TABLE job_campaigns (campaign TEXT NOT NULL,
  job_id INTEGER NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  PRIMARY KEY (campaign, job_id)) STRICT, WITHOUT ROWID;
CREATE TABLE series (job_id INTEGER NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  idx INTEGER NOT NULL, row TEXT NOT NULL, PRIMARY KEY (job_id, idx)) STRICT, WITHOUT ROWID;
CREATE TABLE fits (id INTEGER PRIMARY KEY, campaign TEXT NOT NULL, kind TEXT NOT NULL,
  request TEXT NOT NULL, result TEXT NOT NULL, points TEXT NOT NULL, computed REAL NOT NULL) STRICT;
INSERT INTO jobs (key, spec, phi, gamma_dot, mu, n, method, seed, status, summary, created,
  updated) VALUES ('k', '{"phi":0.84,"dt":0.05}', 0.84, 1e-4, 0, 16, 'sllod', 0, 'done',
  '{"S":1}', 1, 1);
INSERT INTO jobs (key, spec, phi, gamma_dot, mu, n, method, seed, status, created, updated)
  VALUES ('k2', '{"phi":0.84,"gamma_dot":0.01,"N":16,"seed":1,"strain_transient":0.05,
  "strain_measure":0.1}', 0.84, 0.01, 0, 16, 'sllod', 1, 'queued', 1, 1);
INSERT INTO fits (campaign, kind, request, result, points, computed) VALUES
  ('c', 'jammed_fraction', '{"auto":true}', '{"converged":true}', '[]', 1),
  ('c', 'jammed_fraction', '{"model":"jammed_fraction"}', '{"converged":false}', '[]', 2);
PRAGMA user_version = 1;
)sql");
  }
  SqliteStoreOptions o;
  o.path = path;
  o.engine_version = "engine-now";
  SqliteJobStore migrated(o);
  EXPECT_EQ(migrated.schema_version(), 4);
  auto done = migrated.done_jobs(std::nullopt);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].engine_version, "engine-now");
  EXPECT_EQ(done[0].spec["dt"], 0.05);
  auto automatic = migrated.latest_fits("c", "auto");
  ASSERT_EQ(automatic.size(), 1u);
  EXPECT_EQ(automatic[0].id, 1);
  EXPECT_EQ(automatic[0].status, "ok");
  auto user = migrated.fits("c", "user", 10);
  ASSERT_EQ(user.size(), 1u);
  EXPECT_EQ(user[0].status, "failed");
  // The queued old row got its cost from its stored spec: 16 disks x 0.15 / (0.01 x 0.05) steps.
  ClaimFilter cheap;
  cheap.max_particle_steps = 4799;
  EXPECT_FALSE(migrated.claim("w", cheap));
  cheap.max_particle_steps = 4800;
  auto old = migrated.claim("w", cheap);
  ASSERT_TRUE(old);
  EXPECT_EQ(old->job_id, 2);
  EXPECT_EQ(old->estimated_particle_steps, 4800.0);
  EXPECT_EQ(migrated.get(2)->priority, 0);
  ASSERT_EQ(migrated.complete(2, old->token, {{"S", 3}}, {}), LeaseState::kOk);
  // New jobs record the version they were submitted under.
  NewJob j = job("k-new");
  j.engine_version = "engine-next";
  migrated.submit({j});
  auto claimed = migrated.claim("w");
  ASSERT_TRUE(claimed);
  ASSERT_EQ(migrated.complete(claimed->job_id, claimed->token, {{"S", 2}}, {}), LeaseState::kOk);
  done = migrated.done_jobs(std::nullopt);
  ASSERT_EQ(done.size(), 3u);
  EXPECT_EQ(done[2].engine_version, "engine-next");
}

TEST_F(StoreFixture, SameKeyReturnsTheExistingJobAndAttachesTheNewCampaign) {
  auto first = store->submit({job("k1", "alpha")});
  auto again = store->submit({job("k1", "beta"), job("k2", "beta"), job("k2", "")});
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(again.size(), 3u);
  EXPECT_FALSE(first[0].duplicate);
  EXPECT_TRUE(again[0].duplicate);
  EXPECT_EQ(again[0].id, first[0].id);
  EXPECT_FALSE(again[1].duplicate);
  EXPECT_TRUE(again[2].duplicate);  // duplicate within one batch
  EXPECT_EQ(again[2].id, again[1].id);
  auto rec = store->get(first[0].id);
  ASSERT_TRUE(rec);
  EXPECT_EQ(rec->campaigns, (std::vector<std::string>{"alpha", "beta"}));
  JobFilter f;
  f.campaign = "beta";
  EXPECT_EQ(store->list(f).total, 2);
  f.campaign = "alpha";
  EXPECT_EQ(store->list(f).total, 1);
}

TEST_F(StoreFixture, ListFiltersByStatusAndPaginates) {
  for (int i = 0; i < 5; ++i) store->submit({job(name("k", i))});
  ASSERT_TRUE(store->claim("w"));
  JobFilter f;
  f.status = "queued";
  f.limit = 2;
  f.offset = 1;
  JobPage p = store->list(f);
  EXPECT_EQ(p.total, 4);
  ASSERT_EQ(p.jobs.size(), 2u);
  EXPECT_EQ(p.jobs[0].id, 3);
  EXPECT_EQ(p.jobs[1].id, 4);
  f = JobFilter{};
  clock += 5;
  store->cancel(5);
  f.updated_since = clock - 1;
  p = store->list(f);
  ASSERT_EQ(p.jobs.size(), 1u);
  EXPECT_EQ(p.jobs[0].status, "cancelled");
}

TEST_F(StoreFixture, ClaimHandsOutOldestFirstAndNothingWhenEmpty) {
  store->submit({job("a"), job("b")});
  auto l1 = store->claim("w1");
  auto l2 = store->claim("w2");
  ASSERT_TRUE(l1 && l2);
  EXPECT_EQ(l1->job_id, 1);
  EXPECT_EQ(l2->job_id, 2);
  EXPECT_NE(l1->token, l2->token);
  EXPECT_EQ(l1->attempt, 1);
  EXPECT_EQ(l1->spec["phi"], 0.84);
  EXPECT_FALSE(store->claim("w3"));
  EXPECT_EQ(store->get(1)->status, "running");
  EXPECT_EQ(*store->get(1)->worker, "w1");
}

// Leases that were heard (a heartbeat arrived) and then went silent: real losses, each spends.
TEST_F(StoreFixture, ExpiredLeaseRequeuesThenFailsAfterMaxAttempts) {
  store->submit({job("a")});
  auto l1 = store->claim("w1");
  ASSERT_TRUE(l1);
  ASSERT_EQ(store->heartbeat(1, l1->token, {}), LeaseState::kOk);
  clock += 9;
  EXPECT_EQ(store->requeue_expired(), 0);  // not yet expired
  clock += 2;
  EXPECT_EQ(store->requeue_expired(), 1);
  EXPECT_EQ(store->get(1)->status, "queued");
  auto l2 = store->claim("w2");
  ASSERT_TRUE(l2);
  EXPECT_EQ(l2->attempt, 2);
  ASSERT_EQ(store->heartbeat(1, l2->token, {}), LeaseState::kOk);
  // The first holder is stale now: it may neither beat nor complete.
  EXPECT_EQ(store->heartbeat(1, l1->token, {}), LeaseState::kLost);
  EXPECT_EQ(store->complete(1, l1->token, json::object(), {}), LeaseState::kLost);
  clock += 11;
  EXPECT_FALSE(store->claim("w3"));  // the claim itself reaps: attempts exhausted
  auto rec = store->get(1);
  EXPECT_EQ(rec->status, "failed");
  ASSERT_TRUE(rec->error);
  EXPECT_NE(rec->error->find("lease expired on attempt 2 of 2"), std::string::npos) << *rec->error;
  EXPECT_NE(rec->error->find("w2"), std::string::npos);
}

TEST_F(StoreFixture, HeartbeatExtendsTheLeaseAndStoresProgressAndSeries) {
  store->submit({job("a")});
  auto l = store->claim("w");
  Heartbeat hb;
  hb.progress = 0.25;
  hb.running = {{"S", 1.5}};
  hb.series = {{0, {{"strain", 0.1}}}, {1, {{"strain", 0.2}}}};
  for (int i = 0; i < 3; ++i) {
    clock += 8;  // each beat inside the lease keeps it alive past its first deadline
    ASSERT_EQ(store->heartbeat(1, l->token, hb), LeaseState::kOk);
    EXPECT_EQ(store->requeue_expired(), 0);
  }
  hb.series = {{1, {{"strain", 0.25}}}};  // a re-sent row replaces, never duplicates
  store->heartbeat(1, l->token, hb);
  auto rec = store->get(1);
  EXPECT_DOUBLE_EQ(rec->progress, 0.25);
  EXPECT_EQ(rec->running["S"], 1.5);
  auto rows = store->series(1);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1]["strain"], 0.25);
}

TEST_F(StoreFixture, CancelStopsTheHolderAtItsNextHeartbeat) {
  store->submit({job("a"), job("b")});
  auto l = store->claim("w");
  EXPECT_EQ(*store->cancel(1), "cancelled");
  EXPECT_EQ(store->heartbeat(1, l->token, {}), LeaseState::kCancelled);
  EXPECT_EQ(store->complete(1, l->token, json::object(), {}), LeaseState::kCancelled);
  EXPECT_EQ(store->get(1)->status, "cancelled");
  EXPECT_EQ(*store->cancel(2), "cancelled");  // queued jobs too
  EXPECT_FALSE(store->claim("w"));
  EXPECT_FALSE(store->cancel(99));
}

TEST_F(StoreFixture, CompleteStoresSummaryAndReplacesStreamedSeries) {
  store->submit({job("a", "c")});
  auto l = store->claim("w");
  Heartbeat hb;
  hb.series = {{0, {{"strain", 9.0}}}, {5, {{"strain", 9.5}}}};
  store->heartbeat(1, l->token, hb);
  ASSERT_EQ(store->complete(1, l->token, {{"S", 2.0}}, {{{"strain", 1.0}}, {{"strain", 2.0}}}),
            LeaseState::kOk);
  auto rec = store->get(1);
  EXPECT_EQ(rec->status, "done");
  EXPECT_EQ(rec->summary["S"], 2.0);
  EXPECT_DOUBLE_EQ(rec->progress, 1.0);
  auto rows = store->series(1);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["strain"], 1.0);
  EXPECT_EQ(store->done_count(std::string("c")), 1);
  EXPECT_EQ(store->done_count(std::string("other")), 0);
  EXPECT_EQ(store->done_jobs(std::nullopt).size(), 1u);
  // Only once: the same lease again is told it is done (and nothing changes); others are lost.
  EXPECT_EQ(store->complete(1, l->token, {{"S", 9.0}}, {}), LeaseState::kDone);
  EXPECT_EQ(store->get(1)->summary["S"], 2.0);
  EXPECT_EQ(store->series(1).size(), 2u);
  EXPECT_EQ(store->complete(1, "someone-else", json::object(), {}), LeaseState::kLost);
}

TEST_F(StoreFixture, FailWithRetryRequeuesUntilAttemptsRunOut) {
  store->submit({job("a")});
  auto l1 = store->claim("w");
  store->fail(1, l1->token, "disk full", true);
  EXPECT_EQ(store->get(1)->status, "queued");
  auto l2 = store->claim("w");
  store->fail(1, l2->token, "disk full again", true);
  auto rec = store->get(1);
  EXPECT_EQ(rec->status, "failed");
  EXPECT_EQ(*rec->error, "disk full again");
  store->submit({job("b")});
  auto l3 = store->claim("w");
  store->fail(2, l3->token, "non-finite position", false);
  EXPECT_EQ(store->get(2)->status, "failed");
}

TEST_F(StoreFixture, ConcurrentClaimsNeverShareAJob) {
  std::vector<NewJob> jobs;
  for (int i = 0; i < 300; ++i) jobs.push_back(job(name("k", i)));
  store->submit(jobs);
  std::vector<std::vector<int64_t>> got(6);
  std::vector<std::thread> threads;
  for (size_t t = 0; t < got.size(); ++t) {
    threads.emplace_back([&, t] {
      while (auto l = store->claim(name("w", int(t)))) got[t].push_back(l->job_id);
    });
  }
  for (auto& th : threads) th.join();
  std::set<int64_t> all;
  size_t n = 0;
  for (const auto& g : got) {
    n += g.size();
    all.insert(g.begin(), g.end());
  }
  EXPECT_EQ(n, 300u);
  EXPECT_EQ(all.size(), 300u);
}

TEST_F(StoreFixture, DataSurvivesReopeningAndFitsKeepTheLatestPerKind) {
  store->submit({job("a", "c")});
  FitRecord f;
  f.campaign = "c";
  f.kind = "jammed_fraction";
  f.request = json::object();
  f.result = {{"n", 1}};
  f.points = json::array();
  store->save_fit(f);
  f.result = {{"n", 2}};
  store->save_fit(f);
  f.kind = "scaling/A";
  store->save_fit(f);
  store.reset();
  open();
  EXPECT_EQ(store->get(1)->campaigns, std::vector<std::string>{"c"});
  auto fits = store->latest_fits("c", std::nullopt);
  ASSERT_EQ(fits.size(), 2u);
  EXPECT_EQ(fits[0].kind, "jammed_fraction");
  EXPECT_EQ(fits[0].result["n"], 2);
  EXPECT_TRUE(store->latest_fits("other", std::nullopt).empty());
}

// --- Exactly once (issue 12 item 2) ---

// A retried complete (its first reply lost) answers kDone, and the upload digest it is checked
// by stays readable under that lease only.
TEST_F(StoreFixture, CompleteUnderTheSameLeaseIsIdempotentAndKeepsTheUploadDigest) {
  store->submit({job("a")});
  auto l = store->claim("w");
  ASSERT_EQ(store->record_upload(1, l->token, "digest-1"), LeaseState::kOk);
  EXPECT_EQ(store->upload_digest(1, l->token), "digest-1");
  EXPECT_FALSE(store->upload_digest(1, "other"));
  ASSERT_EQ(store->complete(1, l->token, {{"S", 1.0}}, {}), LeaseState::kOk);
  EXPECT_EQ(store->complete(1, l->token, {{"S", 1.0}}, {}), LeaseState::kDone);
  EXPECT_EQ(store->check_lease(1, l->token), LeaseState::kDone);
  EXPECT_EQ(store->upload_digest(1, l->token), "digest-1");
  EXPECT_EQ(store->heartbeat(1, l->token, {}), LeaseState::kDone);
  EXPECT_EQ(store->record_upload(1, l->token, "digest-2"), LeaseState::kDone);
  EXPECT_EQ(store->upload_digest(1, l->token), "digest-1");
  EXPECT_EQ(store->get(1)->attempts, 1);
}

// A server down for longer than the lease: after the restart each running job has one full
// lease (from the start) for its worker to be heard again; the heartbeat continues the job.
TEST_F(StoreFixture, RestartGivesRunningJobsAFullLeaseAndTheirWorkersContinue) {
  store->submit({job("a"), job("b")});
  auto l = store->claim("w");
  ASSERT_EQ(store->heartbeat(1, l->token, {}), LeaseState::kOk);
  store.reset();
  clock += 100;  // the outage: ten leases
  open();
  EXPECT_EQ(store->requeue_expired(), 0);
  clock += 9.5;
  auto other = store->claim("w2");  // a claim reaps expired leases first: none yet
  ASSERT_TRUE(other);
  EXPECT_EQ(other->job_id, 2);
  ASSERT_EQ(store->heartbeat(1, l->token, {}), LeaseState::kOk);
  clock += 9.5;
  EXPECT_EQ(store->requeue_expired(), 0);  // job 1 was heard, so its lease runs from the beat
  auto rec = store->get(1);
  EXPECT_EQ(rec->status, "running");
  EXPECT_EQ(rec->attempts, 1);
  EXPECT_EQ(rec->handbacks, 0);
  ASSERT_EQ(store->complete(1, l->token, {{"S", 1.0}}, {}), LeaseState::kOk);
}

// A worker that never comes back after the restart: its lease expires one lease after the start,
// as a hand-back (it was never heard since the start: the outage may be why).
TEST_F(StoreFixture, LeaseNotHeardSinceTheRestartIsHandedBackWithoutSpendingAnAttempt) {
  store->submit({job("a")});
  auto l = store->claim("w");
  ASSERT_EQ(store->heartbeat(1, l->token, {}), LeaseState::kOk);
  store.reset();
  clock += 100;
  open();
  clock += 11;
  EXPECT_EQ(store->requeue_expired(), 1);
  auto rec = store->get(1);
  EXPECT_EQ(rec->status, "queued");
  EXPECT_EQ(rec->attempts, 0);
  EXPECT_EQ(rec->handbacks, 1);
  EXPECT_EQ(store->heartbeat(1, l->token, {}), LeaseState::kLost);
}

// Expiry is decided on the monotonic clock: a step of the wall clock by an hour (NTP, a
// suspended VM's host) neither expires a lease nor keeps one alive.
TEST_F(StoreFixture, WallClockStepNeitherExpiresNorExtendsALease) {
  store->submit({job("a")});
  auto l = store->claim("w");
  ASSERT_EQ(store->heartbeat(1, l->token, {}), LeaseState::kOk);
  wall_offset += 3600;
  EXPECT_EQ(store->requeue_expired(), 0);
  EXPECT_EQ(store->get(1)->status, "running");
  wall_offset -= 7200;
  clock += 11;
  EXPECT_EQ(store->requeue_expired(), 1);
  EXPECT_EQ(store->get(1)->attempts, 1);  // heard, then silent: a real loss
}

// A lost claim reply: the lease expires without a single heartbeat. The worker never ran the
// job, so no attempt is spent; past max_handbacks such expiries spend again (a job that kills
// its worker before the first beat still ends failed).
TEST_F(StoreFixture, UnheardLeaseIsAHandBackUntilMaxHandbacks) {
  store.reset();
  open(/*max_attempts=*/2, /*max_handbacks=*/2);
  store->submit({job("a")});
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(store->claim("w"));
    clock += 11;
    EXPECT_EQ(store->requeue_expired(), 1);
    auto rec = store->get(1);
    EXPECT_EQ(rec->status, "queued");
    EXPECT_EQ(rec->attempts, 0);
    EXPECT_EQ(rec->handbacks, i + 1);
    EXPECT_NE(rec->error->find("attempt not spent"), std::string::npos) << *rec->error;
  }
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(store->claim("w"));
    clock += 11;
    EXPECT_EQ(store->requeue_expired(), 1);
  }
  auto rec = store->get(1);
  EXPECT_EQ(rec->status, "failed");
  EXPECT_EQ(rec->attempts, 2);
  EXPECT_EQ(rec->handbacks, 2);
}

TEST_F(StoreFixture, ReleaseQueuesAtOnceWithoutSpendingAnAttempt) {
  store->submit({job("a")});
  for (int i = 0; i < 3; ++i) {  // more hand-backs than max_attempts: never failed
    auto l = store->claim(name("w", i));
    ASSERT_TRUE(l);
    EXPECT_EQ(l->attempt, 1);
    ASSERT_EQ(store->heartbeat(1, l->token, {}), LeaseState::kOk);
    ASSERT_EQ(store->release(1, l->token, "signal", true), LeaseState::kOk);
    EXPECT_EQ(store->release(1, l->token, "signal", true), LeaseState::kLost);
    EXPECT_EQ(store->heartbeat(1, l->token, {}), LeaseState::kLost);
  }
  auto rec = store->get(1);
  EXPECT_EQ(rec->status, "queued");
  EXPECT_EQ(rec->attempts, 0);
  EXPECT_EQ(rec->handbacks, 3);
  EXPECT_NE(rec->error->find("handed back by worker w2 (signal, checkpointed)"), std::string::npos)
      << *rec->error;
  EXPECT_EQ(store->release(99, "x", "signal", false), LeaseState::kNotFound);
}

// An engine failure and fail(retry) both spend: only infrastructure is free.
TEST_F(StoreFixture, FailSpendsAttemptsWhereReleaseDoesNot) {
  store->submit({job("a")});
  auto l1 = store->claim("w");
  store->release(1, l1->token, "time_limit", false);
  auto l2 = store->claim("w");
  store->fail(1, l2->token, "disk full", true);
  EXPECT_EQ(store->get(1)->attempts, 1);
  auto l3 = store->claim("w");
  EXPECT_EQ(l3->attempt, 2);
  store->fail(1, l3->token, "disk full", true);
  EXPECT_EQ(store->get(1)->status, "failed");
}

// --- Queue order, filters, requeue (contracts.md "Queue additions") ---

TEST_F(StoreFixture, ClaimsTakeHighestPriorityFirstThenOldest) {
  NewJob low = job("low"), high1 = job("high1"), high2 = job("high2"), neg = job("neg");
  high1.priority = 5;
  high2.priority = 5;
  neg.priority = -1;
  store->submit({neg, low, high1, high2});
  std::vector<int64_t> order;
  while (auto l = store->claim("w")) order.push_back(l->job_id);
  EXPECT_EQ(order, (std::vector<int64_t>{3, 4, 2, 1}));
  EXPECT_EQ(store->get(3)->priority, 5);
}

// Resubmitting raises a waiting job's priority (never lowers it, never touches others).
TEST_F(StoreFixture, DuplicateWithHigherPriorityRaisesAQueuedJob) {
  store->submit({job("a"), job("b"), job("c")});
  auto running = store->claim("w");  // job 1
  NewJob b = job("b"), a = job("a");
  b.priority = 7;
  a.priority = 7;
  auto out = store->submit({b, a});
  EXPECT_TRUE(out[0].duplicate);
  EXPECT_EQ(store->get(2)->priority, 7);
  EXPECT_EQ(store->get(1)->priority, 0);  // running: left alone
  b.priority = 3;
  store->submit({b});
  EXPECT_EQ(store->get(2)->priority, 7);
  EXPECT_EQ(store->claim("w")->job_id, 2);
}

TEST_F(StoreFixture, ClaimFiltersByEngineVersionAndEstimatedCost) {
  NewJob old_engine = job("old"), big = job("big"), small = job("small"), unknown = job("unknown");
  old_engine.engine_version = "0.1.0";
  old_engine.cost = 10;
  big.engine_version = "0.2.0";
  big.cost = 1e9;
  small.engine_version = "0.2.0";
  small.cost = 1e6;
  unknown.engine_version = "0.2.0";  // no cost known: only uncapped workers take it
  store->submit({old_engine, big, small, unknown});
  ClaimFilter f;
  f.engine_version = "0.2.0";
  f.max_particle_steps = 1e6;
  auto l = store->claim("w", f);
  ASSERT_TRUE(l);
  EXPECT_EQ(l->job_id, 3);
  EXPECT_EQ(l->estimated_particle_steps, 1e6);
  EXPECT_FALSE(store->claim("w", f));
  f.max_particle_steps.reset();
  EXPECT_EQ(store->claim("w", f)->job_id, 2);
  EXPECT_EQ(store->claim("w", f)->job_id, 4);
  EXPECT_FALSE(store->claim("w", f));
  auto any = store->claim("w");
  ASSERT_TRUE(any);
  EXPECT_EQ(any->job_id, 1);
}

TEST_F(StoreFixture, RequeuePutsFailedAndCancelledJobsBackWithAttemptsReset) {
  store->submit({job("a"), job("b"), job("c"), job("d")});
  auto l1 = store->claim("w");
  store->fail(1, l1->token, "non-finite position", false);
  auto l2 = store->claim("w");  // job 2, cancelled while running
  store->cancel(2);
  auto l3 = store->claim("w");  // job 3, done
  store->complete(3, l3->token, {{"S", 1.0}}, {});
  RequeueOutcome o = store->requeue(1);
  EXPECT_TRUE(o.found && o.requeued);
  EXPECT_EQ(o.status, "queued");
  auto rec = store->get(1);
  EXPECT_EQ(rec->attempts, 0);
  EXPECT_FALSE(rec->error);
  EXPECT_FALSE(rec->finished);
  EXPECT_TRUE(store->requeue(2).requeued);
  EXPECT_EQ(store->heartbeat(2, l2->token, {}), LeaseState::kLost);  // the old holder stops
  o = store->requeue(3);
  EXPECT_TRUE(o.found);
  EXPECT_FALSE(o.requeued);
  EXPECT_EQ(o.status, "done");
  EXPECT_FALSE(store->requeue(4).requeued);  // queued already
  EXPECT_FALSE(store->requeue(99).found);
  auto again = store->claim("w");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->job_id, 1);
  EXPECT_EQ(again->attempt, 1);
}

}  // namespace
}  // namespace sj::server
