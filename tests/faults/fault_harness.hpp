// Tools for the fault tests: a phase proxy between real workers and the real server that runs an
// action (kill -9 of a worker, kill -9 and restart of the server) at an exact protocol phase,
// raw half-sent requests, and real HDF5 results made by `shearjam-worker run`.
#pragma once
#include <sys/socket.h>

#include <atomic>
#include <memory>
#include <mutex>

#include "tests/integration/service_harness.hpp"

namespace sj::test {

// Where a rule fires: before the request reaches the server (it never arrives), or after the
// server answered and before the answer reaches the worker (the answer is lost; 502 instead).
enum class When { kBefore, kAfter };

struct ProxyRule {
  std::string method;  // "POST", "PUT", "GET"
  std::string suffix;  // end of the path: "/claim", "/heartbeat", "/checkpoint", "/result", "/complete"
  When when = When::kBefore;
  std::function<void()> action;
};

// What went through the proxy, for "its late calls get 409" and "accepted once" checks.
struct ProxyRecord {
  std::string method, path, lease;
  int status = 0;  // 0: no answer (the rule fired or the server was down)
  bool fired = false;
};

// HTTP forwarder on a free loopback port. Each worker talks to the server through it; the rule
// fires once, on the first matching request, while that worker waits for its answer.
class PhaseProxy {
 public:
  explicit PhaseProxy(int upstream_port) : upstream_(upstream_port) {
    auto handler = [this](const httplib::Request& req, httplib::Response& res) { forward(req, res); };
    svr_.Get(".*", handler);
    svr_.Post(".*", handler);
    svr_.Put(".*", handler);
    port_ = svr_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { svr_.listen_after_bind(); });
    wait_until([this] { return svr_.is_running(); }, 10);
  }
  ~PhaseProxy() {
    svr_.stop();
    if (thread_.joinable()) thread_.join();
  }
  void set_rule(ProxyRule r) {
    std::lock_guard lock(mu_);
    rule_ = std::move(r);
    armed_ = true;
  }
  bool fired() {
    std::lock_guard lock(mu_);
    return fired_;
  }
  std::vector<ProxyRecord> records() {
    std::lock_guard lock(mu_);
    return records_;
  }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }

 private:
  // Takes the rule if this request matches it (once).
  std::optional<ProxyRule> take_rule(const httplib::Request& req) {
    std::lock_guard lock(mu_);
    if (!armed_ || req.method != rule_.method) return std::nullopt;
    const std::string& p = req.path;
    if (p.size() < rule_.suffix.size() ||
        p.compare(p.size() - rule_.suffix.size(), rule_.suffix.size(), rule_.suffix) != 0)
      return std::nullopt;
    armed_ = false;
    fired_ = true;
    return rule_;
  }
  void record(const httplib::Request& req, int status, bool fired) {
    std::lock_guard lock(mu_);
    records_.push_back({req.method, req.path, req.get_header_value("X-Lease"), status, fired});
  }
  void forward(const httplib::Request& req, httplib::Response& res) {
    auto rule = take_rule(req);
    if (rule && rule->when == When::kBefore) rule->action();
    httplib::Client cli("127.0.0.1", upstream_);
    cli.set_connection_timeout(5, 0);
    cli.set_read_timeout(30, 0);
    httplib::Headers h;
    for (const char* k : {"X-Lease", "Authorization"})
      if (req.has_header(k)) h.emplace(k, req.get_header_value(k));
    const std::string type = req.get_header_value("Content-Type");
    httplib::Result r = req.method == "GET"   ? cli.Get(req.path, h)
                        : req.method == "PUT" ? cli.Put(req.path, h, req.body, type.c_str())
                                              : cli.Post(req.path, h, req.body, type.c_str());
    if (rule && rule->when == When::kAfter) {
      rule->action();
      record(req, r ? r->status : 0, true);
      res.status = 502;  // the server's answer is lost
      return;
    }
    record(req, r ? r->status : 0, bool(rule));
    if (!r) {
      res.status = 502;
      return;
    }
    res.status = r->status;
    res.set_content(r->body, r->get_header_value("Content-Type").c_str());
  }

  int upstream_;
  int port_ = 0;
  httplib::Server svr_;
  std::thread thread_;
  std::mutex mu_;
  ProxyRule rule_;
  bool armed_ = false, fired_ = false;
  std::vector<ProxyRecord> records_;
};

// A real result file of `spec` and the summary the worker would send with it.
struct MadeResult {
  std::string bytes;
  json summary;
};

inline MadeResult make_result(const std::string& dir, const json& spec, const std::string& tag) {
  const std::string spec_file = dir + "/" + tag + ".json", out = dir + "/" + tag + ".h5";
  std::ofstream(spec_file) << spec.dump();
  Process run({bin("worker/shearjam-worker"), "run", spec_file, "--out", out},
              dir + "/" + tag + ".log");
  if (run.wait_exit(120) != 0) throw std::runtime_error("shearjam-worker run failed: " + run.log());
  // The summary is the last line that parses as a JSON object.
  std::istringstream lines(run.log());
  json summary;
  for (std::string line; std::getline(lines, line);) {
    json j = json::parse(line, nullptr, false);
    if (j.is_object() && j.contains("S")) summary = j;
  }
  if (!summary.is_object()) throw std::runtime_error("no summary in: " + run.log());
  summary.erase("out");
  return {slurp(out), summary};
}

// A connected loopback socket; closed at destruction.
class RawConn {
 public:
  explicit RawConn(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
      throw std::runtime_error("cannot connect to port " + std::to_string(port));
  }
  ~RawConn() {
    if (fd_ >= 0) ::close(fd_);
  }
  void send_all(const std::string& s) {
    size_t done = 0;
    while (done < s.size()) {
      ssize_t n = ::send(fd_, s.data() + done, s.size() - done, MSG_NOSIGNAL);
      if (n <= 0) throw std::runtime_error("send failed");
      done += size_t(n);
    }
  }

 private:
  int fd_ = -1;
};

// Headers of a request with a body of `length` bytes (the caller sends the body, or part of it).
inline std::string request_head(const std::string& method, const std::string& path,
                                size_t length, const std::string& type,
                                const std::string& lease = "") {
  std::string h = method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: " + type +
                  "\r\nContent-Length: " + std::to_string(length) + "\r\n";
  if (!lease.empty()) h += "X-Lease: " + lease + "\r\n";
  return h + "\r\n";
}

// kill -9 of the server, then a fresh one on the same port and data directory.
inline void crash_and_restart(Server& srv, const std::vector<std::string>& extra) {
  srv.process().kill(SIGKILL);
  srv.process().wait_exit(10);
  srv.start(extra, srv.port());
}

// The test acting as a worker: claim, upload, complete, each a plain HTTP call.
struct SyntheticLease {
  int64_t id = 0;
  std::string lease;
  json spec;
};

inline std::optional<SyntheticLease> claim(Api& api, const std::string& name) {
  Reply c = api.post("/api/worker/claim", {{"worker", name}});
  if (c.status != 200) return std::nullopt;
  return SyntheticLease{c.j["id"].get<int64_t>(), c.j["lease"].get<std::string>(), c.j["spec"]};
}

inline int put_result(int port, const SyntheticLease& l, const std::string& bytes) {
  httplib::Client cli("127.0.0.1", port);
  auto r = cli.Put("/api/worker/jobs/" + std::to_string(l.id) + "/result", {{"X-Lease", l.lease}},
                   bytes, "application/x-hdf5");
  return r ? r->status : 0;
}

inline Reply complete(int port, const SyntheticLease& l, const json& summary) {
  httplib::Client cli("127.0.0.1", port);
  auto r = cli.Post("/api/worker/jobs/" + std::to_string(l.id) + "/complete", {{"X-Lease", l.lease}},
                    json{{"summary", summary}, {"series", json::array()}}.dump(), "application/json");
  Reply out;
  if (!r) return out;
  out.status = r->status;
  out.body = r->body;
  out.j = json::parse(r->body, nullptr, false);
  return out;
}

}  // namespace sj::test
