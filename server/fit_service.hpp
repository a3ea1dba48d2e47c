// FitService: runs fits of a campaign's points (common/fit) on request and, debounced, whenever
// new points arrive, on its own thread so submissions and workers never wait for Ceres. Fits
// with a bootstrap run as tasks on a second thread, off the HTTP threads (docs/service.md).
#pragma once
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/util/result.hpp"
#include "server/fit_request.hpp"
#include "server/store/job_store.hpp"

namespace sj::server {

struct FitServiceOptions {
  double debounce_seconds = 5;   // refit once no new point arrived for this long ...
  double max_wait_seconds = 60;  // ... or at the latest this long after the first new point
  int auto_bootstrap = 0;        // resamples of each automatic refit
  std::function<void()> on_fit_saved;  // after each stored fit (the read cache's invalidation)
};

class FitService {
 public:
  FitService(JobStore& store, FitServiceOptions options);
  ~FitService();
  FitService(const FitService&) = delete;
  FitService& operator=(const FitService&) = delete;

  void start();
  void stop();

  // New points in these campaigns ("" = jobs with no campaign).
  void notify(const std::vector<std::string>& campaigns);

  // Fits now on the calling thread and stores the record. An Error for a bad request (field
  // named); a fit that could not run is an Error for "user" and a stored failed record for "auto".
  Result<FitRecord> fit_now(const FitRequest& request, const std::string& origin);

  // Queues the fit as a task (for bootstraps); returns its id at once.
  int64_t submit_task(const FitRequest& request);
  // {"id","status": queued|running|done|failed,"request","fit"?,"error"?}; null if unknown.
  nlohmann::json task_json(int64_t id) const;

  // GET /api/fits: {"campaign","fits","auto","user"} with each record's stale flag.
  nlohmann::json fits_json(const std::string& campaign);

  // Number of automatic refit rounds finished (lets tests wait without sleeping blindly).
  int64_t rounds() const;

 private:
  struct Task {
    FitRequest request;
    std::string status = "queued";
    std::optional<int64_t> fit_id;
    std::optional<Error> error;
    double created = 0, started = 0, finished = 0;
  };

  void refit_loop();
  void task_loop();
  void refit_campaign(const std::string& campaign);
  std::vector<PointRow> campaign_points(const std::string& campaign);
  int64_t save(const FitRecord& rec);

  JobStore& store_;
  FitServiceOptions opt_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::set<std::string> dirty_;
  double first_notify_ = 0, last_notify_ = 0;
  bool stop_ = false;
  int64_t rounds_ = 0;
  std::thread refit_thread_;

  std::condition_variable task_cv_;
  std::map<int64_t, Task> tasks_;  // the last kKeptTasks, by id
  std::deque<int64_t> task_queue_;
  int64_t next_task_ = 1;
  std::thread task_thread_;
};

// The stored record with its derived fields; `stale`: the points it would be given today differ.
nlohmann::json fit_record_json(const FitRecord& r, std::optional<bool> stale = std::nullopt);

}  // namespace sj::server
