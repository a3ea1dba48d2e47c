// PeriodicTask: calls a function every `interval` seconds on its own thread until destroyed.
#pragma once
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace sj::server {

class PeriodicTask {
 public:
  PeriodicTask(double interval_seconds, std::function<void()> fn);
  ~PeriodicTask();
  PeriodicTask(const PeriodicTask&) = delete;
  PeriodicTask& operator=(const PeriodicTask&) = delete;

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace sj::server
