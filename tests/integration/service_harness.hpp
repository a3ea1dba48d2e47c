// Test harness for the service: real shearjam-server / shearjam-worker processes started with
// fork+exec on loopback, a JSON HTTP client, and bounded waits (every wait has a deadline).
#pragma once
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace sj::test {

namespace fs = std::filesystem;
using nlohmann::json;

inline std::string bin(const std::string& rel) { return std::string(SJ_BINARY_DIR) + "/" + rel; }

// A fresh directory per test, removed afterwards.
struct TempDir {
  std::string path;
  explicit TempDir(const std::string& tag) {
    path = (fs::temp_directory_path() / ("sj-" + tag + "-" + std::to_string(::getpid()))).string();
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

// Polls `ok` every 20 ms until it holds or `seconds` pass; returns whether it held.
inline bool wait_until(const std::function<bool()>& ok, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return ok();
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A child process with stdout+stderr to `log`. Killed (SIGKILL) if still alive at destruction.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& log) : log_(log) {
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      FILE* f = std::fopen(log.c_str(), "w");
      if (f) {
        ::dup2(fileno(f), 1);
        ::dup2(fileno(f), 2);
      }
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      std::fprintf(stderr, "exec %s failed\n", args[0]);
      ::_exit(127);
    }
  }
  ~Process() {
    if (running()) kill(SIGKILL);
    wait_exit(5);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  void kill(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  bool running() {
    if (exited_) return false;
    int st = 0;
    pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      exited_ = true;
      status_ = st;
      return false;
    }
    return true;
  }
  // Exit code (or 128+signal), or -1 if still running after `seconds`.
  int wait_exit(double seconds) {
    if (!wait_until([this] { return !running(); }, seconds)) return -1;
    if (WIFEXITED(status_)) return WEXITSTATUS(status_);
    if (WIFSIGNALED(status_)) return 128 + WTERMSIG(status_);
    return -1;
  }
  std::string log() const { return slurp(log_); }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
  std::string log_;
};

struct Reply {
  int status = 0;  // 0: no answer
  std::string body;
  json j;
};

class Api {
 public:
  explicit Api(int port, std::string token = "") : cli_("127.0.0.1", port), token_(std::move(token)) {
    cli_.set_connection_timeout(5, 0);
    cli_.set_read_timeout(30, 0);
  }
  Reply get(const std::string& path) { return wrap(cli_.Get(path, headers())); }
  Reply post(const std::string& path, const json& body) { return post_raw(path, body.dump()); }
  Reply post_raw(const std::string& path, const std::string& body) {
    return wrap(cli_.Post(path, headers(), body, "application/json"));
  }
  void set_token(const std::string& t) { token_ = t; }

 private:
  httplib::Headers headers() const {
    httplib::Headers h;
    if (!token_.empty()) h.emplace("Authorization", "Bearer " + token_);
    return h;
  }
  static Reply wrap(const httplib::Result& r) {
    Reply out;
    if (!r) return out;
    out.status = r->status;
    out.body = r->body;
    out.j = json::parse(r->body, nullptr, false);
    return out;
  }
  httplib::Client cli_;
  std::string token_;
};

// shearjam-server on a free port (--port 0 --port-file), data in `data_dir`.
class Server {
 public:
  Server(const std::string& data_dir, const std::vector<std::string>& extra = {})
      : data_(data_dir) {
    start(extra);
  }
  // port 0: any free port; otherwise that one (a restart keeps the workers' URL).
  void start(const std::vector<std::string>& extra = {}, int port = 0) {
    const std::string port_file = data_ + "/port";
    fs::create_directories(data_);
    fs::remove(port_file);
    std::vector<std::string> argv = {bin("server/shearjam-server"), "--port", std::to_string(port), "--port-file",
                                     port_file, "--data", data_};
    argv.insert(argv.end(), extra.begin(), extra.end());
    proc_ = std::make_unique<Process>(argv, data_ + "/server.log." + std::to_string(starts_++));
    if (!wait_until([&] { return fs::exists(port_file); }, 20))
      throw std::runtime_error("server did not start: " + proc_->log());
    port_ = std::stoi(slurp(port_file));
    Api api(port_);
    if (!wait_until([&] { return api.get("/api/health").status == 200; }, 20))
      throw std::runtime_error("server not healthy: " + proc_->log());
  }
  int port() const { return port_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  Process& process() { return *proc_; }
  Api api(const std::string& token = "") const { return Api(port_, token); }

 private:
  std::string data_;
  int port_ = 0;
  int starts_ = 0;
  std::unique_ptr<Process> proc_;
};

// A tiny SL job that the engine finishes in well under a second.
inline json tiny_job(int64_t seed, const std::string& campaign = "", double phi = 0.84) {
  json j = {{"phi", phi},   {"gamma_dot", 1e-2}, {"N", 16},
            {"seed", seed}, {"strain_transient", 0.05}, {"strain_measure", 0.1},
            {"series_blocks", 8}};
  if (!campaign.empty()) j["campaign"] = campaign;
  return j;
}

// Claims the next job and completes it as a worker would, with summary_of(claimed spec) as its
// summary (synthetic numbers, no engine). Returns the job id, or 0 when the queue was empty.
inline int64_t complete_next(Api& api, int port, const std::function<json(const json&)>& summary_of) {
  Reply c = api.post("/api/worker/claim", {{"worker", "synthetic"}});
  if (c.status != 200) return 0;
  const int64_t id = c.j["id"].get<int64_t>();
  httplib::Client cli("127.0.0.1", port);
  httplib::Headers h = {{"X-Lease", c.j["lease"].get<std::string>()}};
  const std::string base = "/api/worker/jobs/" + std::to_string(id);
  auto put = cli.Put(base + "/result", h, "not really hdf5", "application/x-hdf5");
  if (!put || put->status != 204) throw std::runtime_error("result upload refused");
  auto done = cli.Post(base + "/complete", h,
                       json{{"summary", summary_of(c.j["spec"])}, {"series", json::array()}}.dump(),
                       "application/json");
  if (!done || done->status != 200)
    throw std::runtime_error("complete refused: " + (done ? done->body : std::string("no answer")));
  return id;
}

// Polls a fit task (POST /api/fits with a bootstrap answers 202 with its id) until it finished.
inline json wait_fit_task(Api& api, int64_t task, double seconds) {
  json t;
  wait_until(
      [&] {
        t = api.get("/api/fit-tasks/" + std::to_string(task)).j;
        return t.is_object() && (t["status"] == "done" || t["status"] == "failed");
      },
      seconds);
  return t;
}

}  // namespace sj::test
