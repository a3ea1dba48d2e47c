// SqliteJobStore: the JobStore on one SQLite file (WAL). The only implementation with SQL.
#pragma once
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/store/job_store.hpp"

namespace sj::server {

class Db;

struct SqliteStoreOptions {
  std::string path;              // file, or ":memory:" for tests
  double lease_seconds = 60;     // a claim or heartbeat holds the job this long
  int64_t max_attempts = 3;      // claims per job before an expired lease fails it
  int busy_timeout_ms = 5000;
  int readers = 4;               // extra connections for reads (WAL lets them run beside writes)
  std::function<double()> clock;  // seconds; defaults to the system clock (tests inject one)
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
  std::optional<Lease> claim(const std::string& worker) override;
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

  SqliteStoreOptions opt_;
  std::unique_ptr<Db> db_;
  std::mutex mu_;  // the writer connection, used by one thread at a time
  std::vector<std::unique_ptr<Db>> readers_;
  std::vector<Db*> free_readers_;
  std::mutex pool_mu_;
  std::condition_variable pool_cv_;
};

}  // namespace sj::server
