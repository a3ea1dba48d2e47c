// SqliteJobStore: schema migrations (PRAGMA user_version), the atomic lease claim, heartbeats and
// aggregation queries. Every statement is prepared and bound; none is built from input text.
#include "server/store/sqlite_job_store.hpp"

#include <chrono>
#include <cstdio>
#include <random>

#include "common/spec/job_cost.hpp"
#include "server/store/sqlite.hpp"

namespace sj::server {
namespace {

using nlohmann::json;

// Migration i takes the schema from user_version i to i + 1. Append only; never edit a shipped one.
const char* const kMigrations[] = {
    R"sql(
CREATE TABLE jobs (
  id INTEGER PRIMARY KEY,
  key TEXT NOT NULL UNIQUE,
  spec TEXT NOT NULL,
  phi REAL NOT NULL, gamma_dot REAL NOT NULL, mu REAL NOT NULL, n INTEGER NOT NULL,
  method TEXT NOT NULL, seed INTEGER NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('queued','running','done','failed','cancelled')),
  attempts INTEGER NOT NULL DEFAULT 0,
  worker TEXT, lease_token TEXT, lease_expires REAL,
  progress REAL NOT NULL DEFAULT 0,
  running TEXT, summary TEXT, error TEXT,
  created REAL NOT NULL, updated REAL NOT NULL, finished REAL
) STRICT;
CREATE INDEX jobs_status ON jobs(status, id);
CREATE INDEX jobs_updated ON jobs(updated);
CREATE TABLE job_campaigns (
  campaign TEXT NOT NULL,
  job_id INTEGER NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  PRIMARY KEY (campaign, job_id)
) STRICT, WITHOUT ROWID;
CREATE INDEX job_campaigns_job ON job_campaigns(job_id);
CREATE TABLE series (
  job_id INTEGER NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
  idx INTEGER NOT NULL,
  row TEXT NOT NULL,
  PRIMARY KEY (job_id, idx)
) STRICT, WITHOUT ROWID;
CREATE TABLE fits (
  id INTEGER PRIMARY KEY,
  campaign TEXT NOT NULL, kind TEXT NOT NULL,
  request TEXT NOT NULL, result TEXT NOT NULL, points TEXT NOT NULL,
  computed REAL NOT NULL
) STRICT;
CREATE INDEX fits_latest ON fits(campaign, kind, id);
)sql",
    // 1 -> 2: the engine version a job was submitted under (its protocol, docs/service.md
    // "Points"). Rows stored before get the running server's version (kStampEngineVersion).
    R"sql(
ALTER TABLE jobs ADD COLUMN engine_version TEXT NOT NULL DEFAULT '';
)sql",
    // 2 -> 3: fits as data: who asked (auto/user), whether it converged, the jobs behind its
    // points, their fingerprint (stale detection) and the protocol fitted.
    R"sql(
ALTER TABLE fits ADD COLUMN origin TEXT NOT NULL DEFAULT 'user' CHECK (origin IN ('auto','user'));
ALTER TABLE fits ADD COLUMN status TEXT NOT NULL DEFAULT 'ok' CHECK (status IN ('ok','failed'));
ALTER TABLE fits ADD COLUMN jobs TEXT NOT NULL DEFAULT '[]';
ALTER TABLE fits ADD COLUMN fingerprint TEXT NOT NULL DEFAULT '';
ALTER TABLE fits ADD COLUMN protocol TEXT NOT NULL DEFAULT '';
UPDATE fits SET origin = CASE WHEN json_extract(request, '$.auto') THEN 'auto' ELSE 'user' END,
  status = CASE WHEN json_extract(result, '$.converged') THEN 'ok' ELSE 'failed' END;
CREATE INDEX fits_origin ON fits(campaign, origin, kind, id);
)sql",
    // 3 -> 4: the queue's order and filters (priority, estimated cost) and exactly-once
    // bookkeeping: hand-backs that spent no attempt, the lease that completed the job and the
    // digest of the result uploaded under the current lease. Costs are stamped by kStampCost.
    R"sql(
ALTER TABLE jobs ADD COLUMN priority INTEGER NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN handbacks INTEGER NOT NULL DEFAULT 0;
ALTER TABLE jobs ADD COLUMN cost REAL;
ALTER TABLE jobs ADD COLUMN done_lease TEXT;
ALTER TABLE jobs ADD COLUMN upload_digest TEXT;
CREATE INDEX jobs_queue ON jobs(status, priority DESC, id);
)sql",
};
// After this migration the jobs' engine_version column exists and is stamped (a bound UPDATE:
// the version is not SQL text).
constexpr int kStampEngineVersion = 1;
// After this migration the cost column exists; rows get sj::spec::estimated_particle_steps.
constexpr int kStampCost = 3;
constexpr int kSchemaVersion = int(sizeof kMigrations / sizeof kMigrations[0]);

// Columns of a JobRecord, in the order read_job expects.
constexpr const char* kJobColumns =
    "id, key, spec, status, attempts, progress, running, summary, error, worker, created, updated, "
    "finished, (SELECT json_group_array(campaign) FROM job_campaigns WHERE job_id = jobs.id), "
    "engine_version, priority, handbacks";

json parse_or_null(const std::optional<std::string>& text) {
  if (!text) return nullptr;
  return json::parse(*text, nullptr, false);
}

JobRecord read_job(const Statement& st) {
  JobRecord r;
  r.id = st.int64(0);
  r.key = st.text(1);
  r.spec = json::parse(st.text(2));
  r.status = st.text(3);
  r.attempts = st.int64(4);
  r.progress = st.real(5);
  r.running = parse_or_null(st.text_or_null(6));
  r.summary = parse_or_null(st.text_or_null(7));
  r.error = st.text_or_null(8);
  r.worker = st.text_or_null(9);
  r.created = st.real(10);
  r.updated = st.real(11);
  r.finished = st.real_or_null(12);
  for (const auto& c : json::parse(st.text(13))) r.campaigns.push_back(c.get<std::string>());
  r.engine_version = st.text(14);
  r.priority = st.int64(15);
  r.handbacks = st.int64(16);
  return r;
}

std::string random_token() {
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", (unsigned long long)rng(),
                (unsigned long long)rng());
  return buf;
}

double system_seconds() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

double steady_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace

bool is_status(const std::string& s) {
  for (const char* k : kStatuses)
    if (s == k) return true;
  return false;
}

SqliteJobStore::SqliteJobStore(SqliteStoreOptions options) : opt_(std::move(options)) {
  if (!opt_.clock) opt_.clock = system_seconds;
  if (!opt_.steady) opt_.steady = steady_seconds;
  db_ = std::make_unique<Db>(opt_.path, opt_.busy_timeout_ms);
  migrate();
  start_lease_clocks();
  // An in-memory database is private to its connection: no pool then.
  if (opt_.path != ":memory:") {
    for (int i = 0; i < opt_.readers; ++i) {
      readers_.push_back(std::make_unique<Db>(opt_.path, opt_.busy_timeout_ms));
      free_readers_.push_back(readers_.back().get());
    }
  }
}

SqliteJobStore::ReadConn::ReadConn(SqliteJobStore& s) : s_(s) {
  if (s_.readers_.empty()) {
    writer_lock_ = std::unique_lock(s_.mu_);
    db_ = s_.db_.get();
    return;
  }
  std::unique_lock lock(s_.pool_mu_);
  s_.pool_cv_.wait(lock, [&] { return !s_.free_readers_.empty(); });
  db_ = s_.free_readers_.back();
  s_.free_readers_.pop_back();
}

SqliteJobStore::ReadConn::~ReadConn() {
  if (writer_lock_.owns_lock()) return;
  {
    std::lock_guard lock(s_.pool_mu_);
    s_.free_readers_.push_back(db_);
  }
  s_.pool_cv_.notify_one();
}

SqliteJobStore::~SqliteJobStore() = default;

double SqliteJobStore::now() const { return opt_.clock(); }

int SqliteJobStore::schema_version() {
  std::lock_guard lock(mu_);
  Statement st(*db_, "PRAGMA user_version");
  st.step();
  return int(st.int64(0));
}

void SqliteJobStore::migrate() {
  std::lock_guard lock(mu_);
  Transaction tx(*db_);
  Statement st(*db_, "PRAGMA user_version");
  st.step();
  const int version = int(st.int64(0));
  st.reset();
  if (version > kSchemaVersion) {
    throw StoreError("database schema version " + std::to_string(version) +
                     " is newer than this server's (" + std::to_string(kSchemaVersion) +
                     "): upgrade shearjam-server");
  }
  for (int v = version; v < kSchemaVersion; ++v) {
    db_->exec(kMigrations[v]);
    if (v == kStampEngineVersion) {
      Statement stamp(*db_, "UPDATE jobs SET engine_version = ?1 WHERE engine_version = ''");
      stamp.bind(1, opt_.engine_version).run();
    }
    if (v == kStampCost) stamp_costs();
  }
  if (version != kSchemaVersion) {
    // PRAGMA takes no bound parameters; the value is our own constant.
    db_->exec(("PRAGMA user_version = " + std::to_string(kSchemaVersion)).c_str());
  }
  tx.commit();
}

// Rows stored before the cost column: their stored spec parsed again (one a current engine
// cannot parse keeps NULL, which no max_particle_steps filter admits).
void SqliteJobStore::stamp_costs() {
  Statement rows(*db_, "SELECT id, spec FROM jobs WHERE cost IS NULL");
  Statement set(*db_, "UPDATE jobs SET cost = ?2 WHERE id = ?1");
  while (rows.step()) {
    auto cost = spec::estimated_particle_steps_json(json::parse(rows.text(1), nullptr, false));
    if (!cost) continue;
    set.bind(1, rows.int64(0)).bind(2, *cost).run();
    set.reset();
  }
}

// No worker could be heard before this process started: every running job gets one full lease
// from now before it may expire (the outage grace).
void SqliteJobStore::start_lease_clocks() {
  std::lock_guard lock(mu_);
  Statement st(*db_, "SELECT id FROM jobs WHERE status = 'running'");
  while (st.step()) arm_lease(st.int64(0), false);
}

void SqliteJobStore::arm_lease(int64_t id, bool heard) {
  lease_clocks_[id] = LeaseClock{opt_.steady() + opt_.lease_seconds, heard};
}

std::vector<SubmitOutcome> SqliteJobStore::submit(const std::vector<NewJob>& jobs) {
  std::lock_guard lock(mu_);
  const double t = now();
  Transaction tx(*db_);
  Statement find(*db_, "SELECT id, status FROM jobs WHERE key = ?1");
  Statement insert(*db_,
                   "INSERT INTO jobs (key, spec, phi, gamma_dot, mu, n, method, seed, status, "
                   "created, updated, engine_version, priority, cost) "
                   "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, 'queued', ?9, ?9, ?10, ?11, ?12) "
                   "RETURNING id");
  // A duplicate asked for more urgently lifts a job still waiting; never lowers one.
  Statement raise(*db_,
                  "UPDATE jobs SET priority = ?2, updated = ?3 "
                  "WHERE id = ?1 AND status = 'queued' AND priority < ?2");
  Statement attach(*db_,
                   "INSERT INTO job_campaigns (campaign, job_id) VALUES (?1, ?2) "
                   "ON CONFLICT DO NOTHING");
  std::vector<SubmitOutcome> out;
  out.reserve(jobs.size());
  for (const auto& j : jobs) {
    SubmitOutcome o;
    find.bind(1, j.key);
    if (find.step()) {
      o.id = find.int64(0);
      o.status = find.text(1);
      o.duplicate = true;
      raise.bind(1, o.id).bind(2, j.priority).bind(3, t).run();
      raise.reset();
    } else {
      insert.bind(1, j.key).bind(2, j.spec.dump()).bind(3, j.phi).bind(4, j.gamma_dot);
      insert.bind(5, j.mu).bind(6, j.N).bind(7, j.method).bind(8, j.seed).bind(9, t);
      insert.bind(10, j.engine_version.empty() ? opt_.engine_version : j.engine_version);
      insert.bind(11, j.priority).bind(12, j.cost);
      insert.step();
      o.id = insert.int64(0);
      o.status = "queued";
      insert.reset();
    }
    find.reset();
    if (!j.campaign.empty()) {
      attach.bind(1, j.campaign).bind(2, o.id).run();
      attach.reset();
    }
    out.push_back(o);
  }
  tx.commit();
  return out;
}

std::optional<JobRecord> SqliteJobStore::get(int64_t id) {
  ReadConn rc(*this);
  Db& db = rc.db();
  Statement st(db, std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?1");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  return read_job(st);
}

JobPage SqliteJobStore::list(const JobFilter& f) {
  static const std::string where =
      " FROM jobs WHERE (?1 IS NULL OR status = ?1)"
      " AND (?2 IS NULL OR id IN (SELECT job_id FROM job_campaigns WHERE campaign = ?2))"
      " AND (?3 IS NULL OR updated > ?3)";
  ReadConn rc(*this);
  Db& db = rc.db();
  JobPage page;
  Statement count(db, "SELECT count(*)" + where);
  count.bind(1, f.status).bind(2, f.campaign).bind(3, f.updated_since);
  count.step();
  page.total = count.int64(0);
  Statement st(db, std::string("SELECT ") + kJobColumns + where +
                         " ORDER BY id LIMIT ?4 OFFSET ?5");
  st.bind(1, f.status).bind(2, f.campaign).bind(3, f.updated_since).bind(4, f.limit);
  st.bind(5, f.offset);
  while (st.step()) page.jobs.push_back(read_job(st));
  return page;
}

std::optional<std::string> SqliteJobStore::cancel(int64_t id) {
  std::lock_guard lock(mu_);
  const double t = now();
  Transaction tx(*db_);
  // The lease token stays, so the worker's next heartbeat learns "cancelled" rather than "lost".
  Statement up(*db_,
               "UPDATE jobs SET status = 'cancelled', updated = ?2, finished = ?2 "
               "WHERE id = ?1 AND status IN ('queued', 'running')");
  up.bind(1, id).bind(2, t).run();
  Statement st(*db_, "SELECT status FROM jobs WHERE id = ?1");
  st.bind(1, id);
  std::optional<std::string> status;
  if (st.step()) status = st.text(0);
  tx.commit();
  if (status == "cancelled") lease_clocks_.erase(id);
  return status;
}

RequeueOutcome SqliteJobStore::requeue(int64_t id) {
  std::lock_guard lock(mu_);
  const double t = now();
  Transaction tx(*db_);
  Statement up(*db_,
               "UPDATE jobs SET status = 'queued', attempts = 0, error = NULL, finished = NULL,"
               " worker = NULL, lease_token = NULL, lease_expires = NULL, done_lease = NULL,"
               " upload_digest = NULL, progress = 0, running = NULL, updated = ?2 "
               "WHERE id = ?1 AND status IN ('failed', 'cancelled')");
  up.bind(1, id).bind(2, t).run();
  RequeueOutcome out;
  out.requeued = db_->changes() > 0;
  Statement st(*db_, "SELECT status FROM jobs WHERE id = ?1");
  st.bind(1, id);
  if (st.step()) {
    out.found = true;
    out.status = st.text(0);
  }
  tx.commit();
  return out;
}

// Deadlines are read from the in-memory monotonic lease clocks, not from lease_expires (wall
// time, shown only). A lease that was heard and then went silent spends its attempt; one never
// heard (claim reply lost, or not heard since this server started) is handed back for free.
int64_t SqliteJobStore::requeue_expired_locked() {
  // Running rows this process has no clock for (written by another process): a full lease now.
  Statement running(*db_, "SELECT id FROM jobs WHERE status = 'running'");
  while (running.step()) {
    if (!lease_clocks_.count(running.int64(0))) arm_lease(running.int64(0), false);
  }
  const double ts = opt_.steady();
  std::vector<std::pair<int64_t, bool>> expired;  // (id, heard)
  for (auto it = lease_clocks_.begin(); it != lease_clocks_.end();) {
    if (it->second.deadline < ts) {
      expired.emplace_back(it->first, it->second.heard);
      it = lease_clocks_.erase(it);
    } else {
      ++it;
    }
  }
  if (expired.empty()) return 0;
  const double t = now();
  Statement spend(*db_,
                  "UPDATE jobs SET "
                  " status = CASE WHEN attempts >= ?2 THEN 'failed' ELSE 'queued' END,"
                  " error = 'lease expired on attempt ' || attempts || ' of ' || ?2 ||"
                  "   ' (worker ' || coalesce(worker, '?') || ' stopped reporting)'"
                  "   || coalesce('; before: ' || error, ''),"
                  " finished = CASE WHEN attempts >= ?2 THEN ?1 ELSE NULL END,"
                  " lease_token = NULL, lease_expires = NULL, updated = ?1 "
                  "WHERE id = ?3 AND status = 'running'");
  Statement hand_back(*db_,
                      "UPDATE jobs SET status = 'queued', attempts = max(attempts - 1, 0),"
                      " handbacks = handbacks + 1,"
                      " error = 'lease of worker ' || coalesce(worker, '?') ||"
                      "   ' expired without a heartbeat since the claim or the server start:"
                      " handed back, attempt not spent' || coalesce('; before: ' || error, ''),"
                      " lease_token = NULL, lease_expires = NULL, updated = ?1 "
                      "WHERE id = ?2 AND status = 'running' AND handbacks < ?3");
  int64_t n = 0;
  for (const auto& [id, heard] : expired) {
    if (!heard) {
      hand_back.bind(1, t).bind(2, id).bind(3, opt_.max_handbacks).run();
      hand_back.reset();
      if (db_->changes() > 0) {
        ++n;
        continue;
      }
    }
    spend.bind(1, t).bind(2, opt_.max_attempts).bind(3, id).run();
    spend.reset();
    n += db_->changes();
  }
  return n;
}

int64_t SqliteJobStore::requeue_expired() {
  std::lock_guard lock(mu_);
  Transaction tx(*db_);
  int64_t n = requeue_expired_locked();
  tx.commit();
  return n;
}

std::optional<Lease> SqliteJobStore::claim(const std::string& worker, const ClaimFilter& filter) {
  std::lock_guard lock(mu_);
  const double t = now();
  Transaction tx(*db_);
  requeue_expired_locked();
  Lease lease;
  lease.token = random_token();
  lease.expires = t + opt_.lease_seconds;
  // One statement picks and takes the job: under BEGIN IMMEDIATE no other writer can interleave.
  // A NULL cost (unparseable old spec) passes no max_particle_steps filter.
  Statement st(*db_,
               "UPDATE jobs SET status = 'running', attempts = attempts + 1, worker = ?1,"
               " lease_token = ?2, lease_expires = ?3, updated = ?4, done_lease = NULL,"
               " upload_digest = NULL "
               "WHERE id = (SELECT id FROM jobs WHERE status = 'queued'"
               " AND (?5 IS NULL OR engine_version = ?5) AND (?6 IS NULL OR cost <= ?6)"
               " ORDER BY priority DESC, id LIMIT 1) "
               "RETURNING id, attempts, spec, cost");
  st.bind(1, worker).bind(2, lease.token).bind(3, lease.expires).bind(4, t);
  st.bind(5, filter.engine_version).bind(6, filter.max_particle_steps);
  if (!st.step()) {
    tx.commit();
    return std::nullopt;
  }
  lease.job_id = st.int64(0);
  lease.attempt = st.int64(1);
  lease.spec = json::parse(st.text(2));
  lease.estimated_particle_steps = st.real_or_null(3);
  st.run();
  tx.commit();
  arm_lease(lease.job_id, false);
  return lease;
}

LeaseState SqliteJobStore::lease_state_locked(int64_t id, const std::string& token) {
  Statement st(*db_, "SELECT status, lease_token, done_lease FROM jobs WHERE id = ?1");
  st.bind(1, id);
  if (!st.step()) return LeaseState::kNotFound;
  const std::string status = st.text(0);
  const auto held = st.text_or_null(1);
  if (status == "done" && st.text_or_null(2) == token) return LeaseState::kDone;
  if (!held || *held != token) return LeaseState::kLost;
  if (status == "cancelled") return LeaseState::kCancelled;
  // An expired lease that nobody has taken yet still belongs to its holder.
  return status == "running" ? LeaseState::kOk : LeaseState::kLost;
}

LeaseState SqliteJobStore::check_lease(int64_t id, const std::string& token) {
  std::lock_guard lock(mu_);
  return lease_state_locked(id, token);
}

LeaseState SqliteJobStore::heartbeat(int64_t id, const std::string& token, const Heartbeat& hb) {
  std::lock_guard lock(mu_);
  const double t = now();
  // Relaxed: a heartbeat lost to a power cut is re-sent by the next one (rows are keyed by block),
  // and at FULL 200 workers' beats would take about half the writer's time (docs/reliability.md).
  Transaction tx(*db_, Durability::kRelaxed);
  LeaseState s = lease_state_locked(id, token);
  if (s != LeaseState::kOk) return s;
  Statement up(*db_,
               "UPDATE jobs SET progress = ?2, running = ?3, lease_expires = ?4, updated = ?5 "
               "WHERE id = ?1");
  up.bind(1, id).bind(2, hb.progress).bind(3, hb.running.dump()).bind(4, t + opt_.lease_seconds);
  up.bind(5, t).run();
  Statement row(*db_,
                "INSERT INTO series (job_id, idx, row) VALUES (?1, ?2, ?3) "
                "ON CONFLICT (job_id, idx) DO UPDATE SET row = excluded.row");
  for (const auto& [idx, r] : hb.series) {
    row.bind(1, id).bind(2, idx).bind(3, r.dump()).run();
    row.reset();
  }
  tx.commit();
  arm_lease(id, true);
  return s;
}

LeaseState SqliteJobStore::record_upload(int64_t id, const std::string& token,
                                         const std::string& digest) {
  std::lock_guard lock(mu_);
  Transaction tx(*db_);
  LeaseState s = lease_state_locked(id, token);
  if (s != LeaseState::kOk) return s;
  Statement up(*db_, "UPDATE jobs SET upload_digest = ?2 WHERE id = ?1");
  up.bind(1, id).bind(2, digest).run();
  tx.commit();
  return s;
}

std::optional<std::string> SqliteJobStore::upload_digest(int64_t id, const std::string& token) {
  std::lock_guard lock(mu_);
  Statement st(*db_,
               "SELECT upload_digest FROM jobs WHERE id = ?1 AND "
               "((status = 'running' AND lease_token = ?2) OR (status = 'done' AND done_lease = ?2))");
  st.bind(1, id).bind(2, token);
  if (!st.step()) return std::nullopt;
  return st.text_or_null(0);
}

LeaseState SqliteJobStore::complete(int64_t id, const std::string& token, const json& summary,
                                    const std::vector<json>& series) {
  std::lock_guard lock(mu_);
  const double t = now();
  Transaction tx(*db_);
  LeaseState s = lease_state_locked(id, token);
  if (s != LeaseState::kOk) return s;  // kDone included: done once, under this lease
  Statement up(*db_,
               "UPDATE jobs SET status = 'done', summary = ?2, progress = 1, error = NULL,"
               " lease_token = NULL, lease_expires = NULL, done_lease = ?4, updated = ?3,"
               " finished = ?3 WHERE id = ?1");
  up.bind(1, id).bind(2, summary.dump()).bind(3, t).bind(4, token).run();
  Statement del(*db_, "DELETE FROM series WHERE job_id = ?1");
  del.bind(1, id).run();
  Statement row(*db_, "INSERT INTO series (job_id, idx, row) VALUES (?1, ?2, ?3)");
  for (size_t i = 0; i < series.size(); ++i) {
    row.bind(1, id).bind(2, int64_t(i)).bind(3, series[i].dump()).run();
    row.reset();
  }
  tx.commit();
  lease_clocks_.erase(id);
  return s;
}

LeaseState SqliteJobStore::fail(int64_t id, const std::string& token, const std::string& error,
                                bool retry) {
  std::lock_guard lock(mu_);
  const double t = now();
  Transaction tx(*db_);
  LeaseState s = lease_state_locked(id, token);
  if (s != LeaseState::kOk) return s;
  Statement up(*db_,
               "UPDATE jobs SET "
               " status = CASE WHEN ?3 AND attempts < ?4 THEN 'queued' ELSE 'failed' END,"
               " finished = CASE WHEN ?3 AND attempts < ?4 THEN NULL ELSE ?5 END,"
               " error = ?2, lease_token = NULL, lease_expires = NULL, updated = ?5 "
               "WHERE id = ?1");
  up.bind(1, id).bind(2, error).bind(3, int64_t(retry)).bind(4, opt_.max_attempts).bind(5, t);
  up.run();
  tx.commit();
  lease_clocks_.erase(id);
  return s;
}

LeaseState SqliteJobStore::release(int64_t id, const std::string& token, const std::string& reason,
                                   bool checkpointed) {
  std::lock_guard lock(mu_);
  const double t = now();
  Transaction tx(*db_);
  LeaseState s = lease_state_locked(id, token);
  if (s != LeaseState::kOk) return s;
  const std::string why = " (" + reason + (checkpointed ? ", checkpointed" : ", no checkpoint") +
                          "): attempt not spent";
  Statement up(*db_,
               "UPDATE jobs SET status = 'queued', attempts = max(attempts - 1, 0),"
               " handbacks = handbacks + 1,"
               " error = 'handed back by worker ' || coalesce(worker, '?') || ?2,"
               " lease_token = NULL, lease_expires = NULL, updated = ?3 WHERE id = ?1");
  up.bind(1, id).bind(2, why).bind(3, t).run();
  tx.commit();
  lease_clocks_.erase(id);
  return s;
}

std::vector<json> SqliteJobStore::series(int64_t id) {
  ReadConn rc(*this);
  Db& db = rc.db();
  Statement st(db, "SELECT row FROM series WHERE job_id = ?1 ORDER BY idx");
  st.bind(1, id);
  std::vector<json> rows;
  while (st.step()) rows.push_back(json::parse(st.text(0)));
  return rows;
}

std::vector<DoneJob> SqliteJobStore::done_jobs(const std::optional<std::string>& campaign) {
  ReadConn rc(*this);
  Db& db = rc.db();
  Statement st(db,
               "SELECT id, phi, gamma_dot, mu, n, method, seed, summary, spec, engine_version FROM jobs "
               "WHERE status = 'done' AND (?1 IS NULL OR id IN "
               " (SELECT job_id FROM job_campaigns WHERE campaign = ?1)) ORDER BY id");
  st.bind(1, campaign);
  std::vector<DoneJob> out;
  while (st.step()) {
    DoneJob d;
    d.id = st.int64(0);
    d.phi = st.real(1);
    d.gamma_dot = st.real(2);
    d.mu = st.real(3);
    d.N = st.int64(4);
    d.method = st.text(5);
    d.seed = st.int64(6);
    d.summary = parse_or_null(st.text_or_null(7));
    d.spec = json::parse(st.text(8));
    d.engine_version = st.text(9);
    out.push_back(std::move(d));
  }
  return out;
}

int64_t SqliteJobStore::done_count(const std::optional<std::string>& campaign) {
  ReadConn rc(*this);
  Db& db = rc.db();
  Statement st(db,
               "SELECT count(*) FROM jobs WHERE status = 'done' AND (?1 IS NULL OR id IN "
               " (SELECT job_id FROM job_campaigns WHERE campaign = ?1))");
  st.bind(1, campaign);
  st.step();
  return st.int64(0);
}

std::vector<std::string> SqliteJobStore::campaigns() {
  ReadConn rc(*this);
  Db& db = rc.db();
  Statement st(db, "SELECT DISTINCT campaign FROM job_campaigns ORDER BY campaign");
  std::vector<std::string> out;
  while (st.step()) out.push_back(st.text(0));
  return out;
}

int64_t SqliteJobStore::save_fit(const FitRecord& f) {
  std::lock_guard lock(mu_);
  Transaction tx(*db_);
  Statement st(*db_,
               "INSERT INTO fits (campaign, kind, request, result, points, computed, origin, status,"
               " jobs, fingerprint, protocol) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)"
               " RETURNING id");
  st.bind(1, f.campaign).bind(2, f.kind).bind(3, f.request.dump()).bind(4, f.result.dump());
  st.bind(5, f.points.dump()).bind(6, f.computed == 0 ? now() : f.computed);
  st.bind(7, f.origin).bind(8, f.status).bind(9, json(f.jobs).dump()).bind(10, f.fingerprint);
  st.bind(11, f.protocol);
  st.step();
  int64_t id = st.int64(0);
  st.run();
  tx.commit();
  return id;
}

namespace {

constexpr const char* kFitColumns =
    "id, campaign, kind, request, result, points, computed, origin, status, jobs, fingerprint, "
    "protocol";

FitRecord read_fit(const Statement& st) {
  FitRecord r;
  r.id = st.int64(0);
  r.campaign = st.text(1);
  r.kind = st.text(2);
  r.request = json::parse(st.text(3));
  r.result = json::parse(st.text(4));
  r.points = json::parse(st.text(5));
  r.computed = st.real(6);
  r.origin = st.text(7);
  r.status = st.text(8);
  r.jobs = json::parse(st.text(9)).get<std::vector<int64_t>>();
  r.fingerprint = st.text(10);
  r.protocol = st.text(11);
  return r;
}

}  // namespace

std::vector<FitRecord> SqliteJobStore::latest_fits(const std::string& campaign,
                                                   const std::optional<std::string>& origin) {
  ReadConn rc(*this);
  Db& db = rc.db();
  Statement st(db, std::string("SELECT ") + kFitColumns +
                       " FROM fits f WHERE campaign = ?1 AND id = (SELECT max(id) FROM fits "
                       " WHERE campaign = ?1 AND kind = f.kind AND (?2 IS NULL OR origin = ?2))"
                       " ORDER BY kind");
  st.bind(1, campaign).bind(2, origin);
  std::vector<FitRecord> out;
  while (st.step()) out.push_back(read_fit(st));
  return out;
}

std::vector<FitRecord> SqliteJobStore::fits(const std::string& campaign, const std::string& origin,
                                            int64_t limit) {
  ReadConn rc(*this);
  Db& db = rc.db();
  Statement st(db, std::string("SELECT ") + kFitColumns +
                       " FROM fits WHERE campaign = ?1 AND origin = ?2 ORDER BY id DESC LIMIT ?3");
  st.bind(1, campaign).bind(2, origin).bind(3, limit);
  std::vector<FitRecord> out;
  while (st.step()) out.push_back(read_fit(st));
  return out;
}

std::optional<FitRecord> SqliteJobStore::get_fit(int64_t id) {
  ReadConn rc(*this);
  Db& db = rc.db();
  Statement st(db, std::string("SELECT ") + kFitColumns + " FROM fits WHERE id = ?1");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  return read_fit(st);
}

}  // namespace sj::server
