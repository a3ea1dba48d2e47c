// SqliteJobStore: the JobStore on one SQLite file (WAL). The only implementation with SQL.
#pragma once
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "server/store/job_store.hpp"

namespace sj::server {

class Db;

struct SqliteStoreOptions {
  std::string path;              // file, or ":memory:" for tests
  double lease_seconds = 60;     // a claim or heartbeat holds the job this long
  int64_t max_attempts = 3;      // claims per job before an expired lease fails it
  // Unheard expiries (no heartbeat) count as hand-backs up to this many per job; past it they
  // spend attempts, so a job that kills its worker before the first beat still ends failed.
  int64_t max_handbacks = 20;
  int busy_timeout_ms = 5000;
  int readers = 4;               // extra connections for reads (WAL lets them run beside writes)
  std::function<double()> clock;  // wall seconds, for display; defaults to the system clock
  // Monotonic seconds that lease expiry is decided on (defaults to steady_clock; tests inject
  // one). A step of the wall clock neither expires nor extends a lease.
  std::function<double()> steady;
  // Recorded with jobs submitted without one, and stamped on rows older than the column.
  std::string engine_version = "unknown";
};

class SqliteJobStore final : public JobStore {
 public:
  explicit SqliteJobStore(SqliteStoreOptions options);
  ~SqliteJobStore() override;

  int schema_version();

  std::vector<SubmitOutcome> submit(const std::vector<NewJob>& jobs) override;
  std::optional<JobRecord> get(int64_t id) override;
  JobPage list(const JobFilter& filter) override;
  std::optional<std::string> cancel(int64_t id) override;
  std::optional<Lease> claim(const std::string& worker, const ClaimFilter& filter = {}) override;
  LeaseState record_upload(int64_t id, const std::string& token,
                           const std::string& digest) override;
  std::optional<std::string> upload_digest(int64_t id, const std::string& token) override;
  LeaseState release(int64_t id, const std::string& token, const std::string& reason,
                     bool checkpointed) override;
  RequeueOutcome requeue(int64_t id) override;
  LeaseState check_lease(int64_t id, const std::string& token) override;
  LeaseState heartbeat(int64_t id, const std::string& token, const Heartbeat& hb) override;
  LeaseState complete(int64_t id, const std::string& token, const nlohmann::json& summary,
                      const std::vector<nlohmann::json>& series) override;
  LeaseState fail(int64_t id, const std::string& token, const std::string& error,
                  bool retry) override;
  int64_t requeue_expired() override;
  std::vector<nlohmann::json> series(int64_t id) override;
  std::vector<DoneJob> done_jobs(const std::optional<std::string>& campaign) override;
  int64_t done_count(const std::optional<std::string>& campaign) override;
  std::vector<std::string> campaigns() override;
  int64_t save_fit(const FitRecord& fit) override;
  std::vector<FitRecord> latest_fits(const std::string& campaign,
                                     const std::optional<std::string>& origin) override;
  std::vector<FitRecord> fits(const std::string& campaign, const std::string& origin,
                              int64_t limit) override;
  std::optional<FitRecord> get_fit(int64_t id) override;

 private:
  void migrate();
  void stamp_costs();
  void start_lease_clocks();
  double now() const;
  LeaseState lease_state_locked(int64_t id, const std::string& token);
  int64_t requeue_expired_locked();

  // A read connection from the pool (or the writer when there is no pool), returned on scope exit.
  class ReadConn {
   public:
    explicit ReadConn(SqliteJobStore& s);
    ~ReadConn();
    Db& db() { return *db_; }

   private:
    SqliteJobStore& s_;
    Db* db_ = nullptr;
    std::unique_lock<std::mutex> writer_lock_;
  };

  // Lease deadlines on the monotonic clock, per running job, kept in memory: a restart gives
  // every running job one full lease from the start (its worker could not be heard before).
  struct LeaseClock {
    double deadline = 0;  // opt_.steady() seconds
    bool heard = false;   // a heartbeat arrived under this lease in this process
  };
  void arm_lease(int64_t id, bool heard);

  SqliteStoreOptions opt_;
  std::unique_ptr<Db> db_;
  std::mutex mu_;  // the writer connection and lease_clocks_, used by one thread at a time
  std::unordered_map<int64_t, LeaseClock> lease_clocks_;
  std::vector<std::unique_ptr<Db>> readers_;
  std::vector<Db*> free_readers_;
  std::mutex pool_mu_;
  std::condition_variable pool_cv_;
};

}  // namespace sj::server
