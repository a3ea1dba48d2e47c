// HTTP calls of the worker protocol, with failures sorted into unreachable / lease gone /
// rejected so the poll loop can pick retry, drop or fail.
#include "worker/service/server_client.hpp"

namespace sj::worker {

using nlohmann::json;

ServerClient::ServerClient(const std::string& url, std::string token, double timeout_seconds)
    : cli_(std::make_unique<httplib::Client>(url)), token_(std::move(token)) {
  if (!cli_->is_valid()) throw std::invalid_argument("--server: not a usable URL: " + url);
  const auto t = std::chrono::milliseconds(int64_t(timeout_seconds * 1e3));
  cli_->set_connection_timeout(t);
  cli_->set_read_timeout(t);
  cli_->set_write_timeout(t);
  cli_->set_keep_alive(true);
  cli_->set_tcp_nodelay(true);
}

httplib::Result ServerClient::send(const std::string& method, const std::string& path,
                                   const std::string& lease, const std::string& body,
                                   const std::string& content_type) {
  httplib::Headers h;
  if (!token_.empty()) h.emplace("Authorization", "Bearer " + token_);
  if (!lease.empty()) h.emplace("X-Lease", lease);
  std::lock_guard lock(mu_);
  if (method == "GET") return cli_->Get(path, h);
  if (method == "PUT") return cli_->Put(path, h, body, content_type);
  return cli_->Post(path, h, body, content_type);
}

void ServerClient::check(const httplib::Result& r, const std::string& what) {
  if (!r) throw ServerUnreachable(what + ": " + httplib::to_string(r.error()));
  if (r->status >= 200 && r->status < 300) return;
  json j = json::parse(r->body, nullptr, false);
  std::string msg = j.is_object() && j.contains("error") && j["error"].is_string()
                        ? j["error"].get<std::string>()
                        : r->body.substr(0, 200);
  if (r->status == 409 && j.is_object() && j.value("action", "") == "stop")
    throw LeaseGone(msg, j.value("reason", "") == "cancelled");
  // A server restarting behind a proxy answers 502/503: treat like no answer.
  if (r->status == 502 || r->status == 503) throw ServerUnreachable(what + ": " + msg);
  throw ServerRejected(what + ": HTTP " + std::to_string(r->status) + ": " + msg, r->status);
}

const char* to_string(ReleaseReason r) {
  switch (r) {
    case ReleaseReason::kSignal: return "signal";
    case ReleaseReason::kTimeLimit: return "time_limit";
    case ReleaseReason::kShutdown: return "shutdown";
  }
  return "shutdown";
}

std::optional<ClaimedJob> ServerClient::claim(const ClaimRequest& request) {
  json body = {{"worker", request.worker}};
  if (!request.engine_version.empty()) body["engine_version"] = request.engine_version;
  if (request.max_particle_steps) body["max_particle_steps"] = *request.max_particle_steps;
  auto r = send("POST", "/api/worker/claim", "", body.dump(), "application/json");
  check(r, "claim");
  if (r->status == 204) return std::nullopt;
  json j = json::parse(r->body);
  ClaimedJob c;
  c.id = j.at("id").get<int64_t>();
  c.lease = j.at("lease").get<std::string>();
  c.attempt = j.value("attempt", int64_t(1));
  c.spec = j.at("spec");
  c.lease_seconds = j.value("lease_seconds", 60.0);
  c.heartbeat_seconds = j.value("heartbeat_seconds", c.lease_seconds / 4);
  c.has_checkpoint = j.value("checkpoint", false);
  if (j.contains("estimated_particle_steps") && j["estimated_particle_steps"].is_number())
    c.estimated_particle_steps = j["estimated_particle_steps"].get<double>();
  return c;
}

bool ServerClient::heartbeat(const ClaimedJob& job, const json& body) {
  auto r = send("POST", "/api/worker/jobs/" + std::to_string(job.id) + "/heartbeat", job.lease,
                body.dump(), "application/json");
  try {
    check(r, "heartbeat");
  } catch (const LeaseGone& g) {
    if (g.cancelled) return false;
    throw;
  }
  return true;
}

void ServerClient::put_checkpoint(const ClaimedJob& job, const std::string& bytes) {
  check(send("PUT", "/api/worker/jobs/" + std::to_string(job.id) + "/checkpoint", job.lease, bytes,
             "application/x-hdf5"),
        "checkpoint upload");
}

std::optional<std::string> ServerClient::get_checkpoint(const ClaimedJob& job) {
  auto r = send("GET", "/api/worker/jobs/" + std::to_string(job.id) + "/checkpoint", job.lease, "",
                "");
  if (r && r->status == 404) return std::nullopt;
  check(r, "checkpoint download");
  return r->body;
}

void ServerClient::put_result(const ClaimedJob& job, const std::string& bytes) {
  check(send("PUT", "/api/worker/jobs/" + std::to_string(job.id) + "/result", job.lease, bytes,
             "application/x-hdf5"),
        "result upload");
}

void ServerClient::complete(const ClaimedJob& job, const json& body) {
  check(send("POST", "/api/worker/jobs/" + std::to_string(job.id) + "/complete", job.lease,
             body.dump(), "application/json"),
        "complete");
}

void ServerClient::fail(const ClaimedJob& job, const std::string& error, bool retry) {
  check(send("POST", "/api/worker/jobs/" + std::to_string(job.id) + "/fail", job.lease,
             json{{"error", error}, {"retry", retry}}.dump(), "application/json"),
        "fail");
}

bool ServerClient::release(const ClaimedJob& job, ReleaseReason reason, bool checkpointed) {
  auto r = send("POST", "/api/worker/jobs/" + std::to_string(job.id) + "/release", job.lease,
                json{{"reason", to_string(reason)}, {"checkpointed", checkpointed}}.dump(),
                "application/json");
  if (r && r->status == 404) return false;
  check(r, "release");
  return true;
}

bool ServerClient::healthy() {
  auto r = send("GET", "/api/health", "", "", "");
  return r && r->status == 200;
}

}  // namespace sj::worker
