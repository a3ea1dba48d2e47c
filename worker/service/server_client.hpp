// ServerClient: the worker's side of the lease protocol (docs/service.md "Worker protocol") over
// cpp-httplib. Thread-safe (the heartbeat thread and the job thread share it).
#pragma once
#include <httplib.h>

#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

namespace sj::worker {

// The server did not answer (down, restarting, network): retry later with backoff.
struct ServerUnreachable : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// The server answered "this lease is no longer yours" (409): drop the job.
struct LeaseGone : std::runtime_error {
  LeaseGone(const std::string& msg, bool cancelled) : std::runtime_error(msg), cancelled(cancelled) {}
  bool cancelled;  // true: the job was cancelled; false: lease expired / given to another worker
};
// Any other non-success answer, with the server's error text.
struct ServerRejected : std::runtime_error {
  ServerRejected(const std::string& msg, int status) : std::runtime_error(msg), status(status) {}
  int status;
};

struct ClaimedJob {
  int64_t id = 0;
  std::string lease;
  int64_t attempt = 0;
  nlohmann::json spec;
  double lease_seconds = 60, heartbeat_seconds = 15;
  bool has_checkpoint = false;
  std::optional<double> estimated_particle_steps;  // the server's cost estimate, when it sends one
};

// What a worker asks for (docs/service.md "Claim"): only jobs of its engine version, and with a
// time limit only jobs whose estimated cost fits the time left.
struct ClaimRequest {
  std::string worker;
  std::string engine_version;
  std::optional<double> max_particle_steps;
};

// Why a job goes back to the queue without spending an attempt.
enum class ReleaseReason { kSignal, kTimeLimit, kShutdown };
const char* to_string(ReleaseReason r);

class ServerClient {
 public:
  ServerClient(const std::string& url, std::string token, double timeout_seconds = 30);

  std::optional<ClaimedJob> claim(const ClaimRequest& request);
  // false: the server says stop (job cancelled); throws LeaseGone when the lease is lost.
  bool heartbeat(const ClaimedJob& job, const nlohmann::json& body);
  void put_checkpoint(const ClaimedJob& job, const std::string& bytes);
  std::optional<std::string> get_checkpoint(const ClaimedJob& job);
  void put_result(const ClaimedJob& job, const std::string& bytes);
  void complete(const ClaimedJob& job, const nlohmann::json& body);
  void fail(const ClaimedJob& job, const std::string& error, bool retry);
  // Hands the job back (POST .../release). false: this server has no release endpoint (404),
  // the caller falls back to fail with retry. Throws LeaseGone when the lease is already gone.
  bool release(const ClaimedJob& job, ReleaseReason reason, bool checkpointed);
  bool healthy();

 private:
  httplib::Result send(const std::string& method, const std::string& path,
                       const std::string& lease, const std::string& body,
                       const std::string& content_type);
  // Throws the exception matching a failed reply; returns for 2xx.
  void check(const httplib::Result& r, const std::string& what);

  std::mutex mu_;
  std::unique_ptr<httplib::Client> cli_;
  std::string token_;
};

}  // namespace sj::worker
