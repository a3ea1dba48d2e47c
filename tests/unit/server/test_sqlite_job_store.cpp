// SqliteJobStore against a real SQLite file with an injected clock: dedupe, campaigns, the lease
// life cycle (claim, heartbeat, expiry, attempts cap, cancel, stale holders) and migrations.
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
  double clock = 1000.0;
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
  void open(int64_t max_attempts = 2) {
    SqliteStoreOptions o;
    o.path = dir + "/db.sqlite";
    o.lease_seconds = 10;
    o.max_attempts = max_attempts;
    o.clock = [this] { return clock; };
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
  EXPECT_EQ(store->schema_version(), 3);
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
  EXPECT_EQ(migrated.schema_version(), 3);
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
  // New jobs record the version they were submitted under.
  NewJob j = job("k-new");
  j.engine_version = "engine-next";
  migrated.submit({j});
  auto claimed = migrated.claim("w");
  ASSERT_TRUE(claimed);
  ASSERT_EQ(migrated.complete(claimed->job_id, claimed->token, {{"S", 2}}, {}), LeaseState::kOk);
  done = migrated.done_jobs(std::nullopt);
  ASSERT_EQ(done.size(), 2u);
  EXPECT_EQ(done[1].engine_version, "engine-next");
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

TEST_F(StoreFixture, ExpiredLeaseRequeuesThenFailsAfterMaxAttempts) {
  store->submit({job("a")});
  auto l1 = store->claim("w1");
  ASSERT_TRUE(l1);
  clock += 9;
  EXPECT_EQ(store->requeue_expired(), 0);  // not yet expired
  clock += 2;
  EXPECT_EQ(store->requeue_expired(), 1);
  EXPECT_EQ(store->get(1)->status, "queued");
  auto l2 = store->claim("w2");
  ASSERT_TRUE(l2);
  EXPECT_EQ(l2->attempt, 2);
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
  EXPECT_EQ(store->complete(1, l->token, json::object(), {}), LeaseState::kLost);  // only once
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

}  // namespace
}  // namespace sj::server
