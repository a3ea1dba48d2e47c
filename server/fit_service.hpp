// FitService: runs fits of a campaign's points (common/fit) on request and, debounced, whenever
// new points arrive, on its own thread so submissions and workers never wait for Ceres.
#pragma once
#include <condition_variable>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/util/result.hpp"
#include "server/store/job_store.hpp"

namespace sj::server {

class FitService {
 public:
  // debounce_seconds: wait this long after the last new point before refitting.
  FitService(JobStore& store, double debounce_seconds);
  ~FitService();
  FitService(const FitService&) = delete;
  FitService& operator=(const FitService&) = delete;

  void start();
  void stop();

  // New points in these campaigns ("" = jobs with no campaign).
  void notify(const std::vector<std::string>& campaigns);

  // POST /api/fits: validates the request (errors name the field), fits now, stores the result.
  Result<FitRecord> fit_now(const nlohmann::json& request);

  // Number of automatic refit rounds finished (lets tests wait without sleeping blindly).
  int64_t rounds() const;

 private:
  void loop();
  void refit_campaign(const std::string& campaign);

  JobStore& store_;
  double debounce_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::set<std::string> dirty_;
  double last_notify_ = 0;
  bool stop_ = false;
  int64_t rounds_ = 0;
  std::thread thread_;
};

nlohmann::json fit_record_json(const FitRecord& r);

}  // namespace sj::server
