// PeriodicTask: a background loop that survives its function's exceptions (logged, not fatal).
#include "server/periodic_task.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <exception>

namespace sj::server {

PeriodicTask::PeriodicTask(double interval_seconds, std::function<void()> fn) {
  thread_ = std::thread([this, interval_seconds, fn = std::move(fn)] {
    std::unique_lock lock(mu_);
    while (!cv_.wait_for(lock, std::chrono::duration<double>(interval_seconds),
                         [this] { return stop_; })) {
      lock.unlock();
      try {
        fn();
      } catch (const std::exception& e) {
        spdlog::error("background task: {}", e.what());
      }
      lock.lock();
    }
  });
}

PeriodicTask::~PeriodicTask() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

}  // namespace sj::server
