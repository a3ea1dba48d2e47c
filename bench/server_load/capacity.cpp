// Capacity of shearjam-server on loopback: W simulated workers (each its own keep-alive
// connection: claim, heartbeats, result upload, complete; idle polls on an empty queue) and R
// dashboard-like readers (points, a jobs page, fits, then a pause) for a fixed time, against one
// or more server binaries in turn (--compare: the same load on another build, side by side).
// Prints per request kind the count, p50/p99/max latency and errors, the clients that never got
// an answer or waited longer than --starved-ms once, and the server's CPU use, with the machine,
// command and date (docs/service.md "Capacity").
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/common/shell_output.hpp"
#include "bench/common/whole_number.hpp"
#include "worker/cli/cli.hpp"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct Options {
  int workers = 200, readers = 100, jobs = 3000;
  double seconds = 20, heartbeat = 1.0, idle_poll = 2.0, reader_pause = 1.0, starved_ms = 5000;
  std::vector<std::string> servers;  // "PATH" or "PATH ARG ARG..."
};

double cpu_seconds(pid_t pid) {  // utime + stime of the process from /proc
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(in)), {});
  const auto close = s.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream f(s.substr(close + 2));
  std::string tok;
  double ut = 0, st = 0;
  for (int i = 3; i <= 15 && f >> tok; ++i) {
    if (i == 14) ut = std::atof(tok.c_str());
    if (i == 15) st = std::atof(tok.c_str());
  }
  return (ut + st) / double(sysconf(_SC_CLK_TCK));
}

// Latencies of one request kind, merged from all client threads at the end.
struct Kind {
  std::vector<double> ms;
  int errors = 0;
};

struct Client {
  std::map<std::string, Kind> kinds;
  double worst_ms = 0;
  int answered = 0;
};

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * double(v.size())))];
}

// Times one request; counts no answer and 5xx as errors, 4xx other than `ok_also` too.
template <typename F>
httplib::Result timed(Client& c, const std::string& kind, F call, int ok_also = 0) {
  auto a = Clock::now();
  httplib::Result r = call();
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - a).count();
  Kind& k = c.kinds[kind];
  k.ms.push_back(ms);
  c.worst_ms = std::max(c.worst_ms, ms);
  if (!r || (r->status >= 400 && r->status != ok_also))
    ++k.errors;
  else
    ++c.answered;
  return r;
}

json job(int i) {
  return {{"phi", 0.82 + 0.002 * (i % 20)}, {"gamma_dot", 1e-3},
          {"N", 64 << (i / 20 % 3)},        {"seed", i / 60},
          {"strain_transient", 0.1},        {"strain_measure", 0.2},
          {"campaign", "capacity"}};
}

json summary_for(const json& spec) {
  const double phi = spec.value("phi", 0.84);
  const double f = phi > 0.842 ? 1.0 : 0.2;
  return {{"S", 1e-4 * f},        {"S_err", 1e-6},        {"P", 1e-3 * f}, {"P_err", 1e-5},
          {"jammed_fraction", f}, {"jammed_samples", 40}, {"samples", 40}};
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

void worker_loop(int port, int index, const Options& o, Clock::time_point end, Client& c) {
  httplib::Client cli("127.0.0.1", port);
  cli.set_keep_alive(true);
  cli.set_tcp_nodelay(true);
  cli.set_connection_timeout(30, 0);
  cli.set_read_timeout(60, 0);
  const std::string claim = json{{"worker", "sim-" + std::to_string(index)}}.dump();
  while (Clock::now() < end) {
    auto r =
        timed(c, "claim", [&] { return cli.Post("/api/worker/claim", claim, "application/json"); });
    if (!r || r->status != 200) {
      sleep_s(o.idle_poll);
      continue;
    }
    json lease = json::parse(r->body, nullptr, false);
    if (!lease.is_object()) continue;
    const std::string base = "/api/worker/jobs/" + std::to_string(lease["id"].get<int64_t>());
    httplib::Headers h = {{"X-Lease", lease["lease"].get<std::string>()}};
    for (int beat = 1; beat <= 2; ++beat) {
      sleep_s(o.heartbeat);
      timed(c, "heartbeat", [&] {
        return cli.Post(base + "/heartbeat", h, json{{"progress", 0.4 * beat}}.dump(),
                        "application/json");
      });
    }
    timed(c, "result", [&] {
      return cli.Put(base + "/result", h, std::string(4096, 'r'), "application/x-hdf5");
    });
    const std::string done =
        json{{"summary", summary_for(lease["spec"])}, {"series", json::array()}}.dump();
    timed(c, "complete", [&] { return cli.Post(base + "/complete", h, done, "application/json"); });
  }
}

void reader_loop(int port, int index, const Options& o, Clock::time_point end, Client& c) {
  httplib::Client cli("127.0.0.1", port);
  cli.set_keep_alive(true);
  cli.set_tcp_nodelay(true);
  cli.set_connection_timeout(30, 0);
  cli.set_read_timeout(60, 0);
  // Browsers ask for compressed replies; so does this reader (and decompresses them).
  const httplib::Headers gz = {{"Accept-Encoding", "gzip, deflate, br"}};
  for (int k = 0; Clock::now() < end; ++k) {
    timed(c, "points", [&] { return cli.Get("/api/points?campaign=capacity", gz); });
    timed(c, "jobs page", [&] {
      return cli.Get(
          "/api/jobs?campaign=capacity&limit=50&offset=" + std::to_string((index * 50 + k) % 3000),
          gz);
    });
    timed(c, "fits", [&] { return cli.Get("/api/fits?campaign=capacity", gz); });
    sleep_s(o.reader_pause);
  }
}

int run_one(const std::string& server, const Options& o) {
  std::istringstream words(server);
  std::vector<std::string> argv_s;
  for (std::string w; words >> w;) argv_s.push_back(w);
  const std::string dir = "/tmp/sj-bench-capacity-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string port_file = dir + "/port";
  for (const std::string a : {"--port", "0", "--port-file"}) argv_s.push_back(a);
  argv_s.push_back(port_file);
  argv_s.push_back("--data");
  argv_s.push_back(dir + "/data");
  argv_s.push_back("--fit-debounce");
  argv_s.push_back("3600");
  pid_t pid = fork();
  if (pid == 0) {
    FILE* f = std::fopen((dir + "/server.log").c_str(), "w");
    if (f) dup2(fileno(f), 2);
    std::vector<char*> args;
    for (auto& a : argv_s) args.push_back(a.data());
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  int port = 0;
  for (int i = 0; i < 1000 && !port; ++i) {
    std::ifstream in(port_file);
    if (!(in >> port)) port = 0;
    if (!port) sleep_s(0.01);
  }
  if (!port) {
    std::fprintf(stderr, "server did not start: %s\n", server.c_str());
    kill(pid, SIGKILL);
    return 1;
  }
  {
    httplib::Client cli("127.0.0.1", port);
    cli.set_read_timeout(120, 0);
    for (int start = 0; start < o.jobs; start += 500) {
      json jobs = json::array();
      for (int i = start; i < std::min(o.jobs, start + 500); ++i) jobs.push_back(job(i));
      cli.Post("/api/jobs", json{{"jobs", jobs}}.dump(), "application/json");
    }
  }
  std::vector<Client> workers(size_t(o.workers)), readers(size_t(o.readers));
  const double cpu0 = cpu_seconds(pid);
  const auto t0 = Clock::now();
  const auto end =
      t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  std::vector<std::thread> threads;
  for (int i = 0; i < o.workers; ++i)
    threads.emplace_back(worker_loop, port, i, std::cref(o), end, std::ref(workers[size_t(i)]));
  for (int i = 0; i < o.readers; ++i)
    threads.emplace_back(reader_loop, port, i, std::cref(o), end, std::ref(readers[size_t(i)]));
  for (auto& t : threads) t.join();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu = cpu_seconds(pid) - cpu0;
  int done_jobs = 0;
  {
    httplib::Client cli("127.0.0.1", port);
    auto r = cli.Get("/api/jobs?status=done&limit=1");
    if (r && r->status == 200) done_jobs = json::parse(r->body)["total"].get<int>();
  }
  kill(pid, SIGTERM);
  int st = 0;
  waitpid(pid, &st, 0);

  std::printf("\nserver: %s\n", server.c_str());
  std::map<std::string, Kind> all;
  auto merge = [&](const std::vector<Client>& cs, int& starved, int& silent, double& worst) {
    for (const auto& c : cs) {
      for (const auto& [name, k] : c.kinds) {
        all[name].ms.insert(all[name].ms.end(), k.ms.begin(), k.ms.end());
        all[name].errors += k.errors;
      }
      if (c.worst_ms > o.starved_ms) ++starved;
      if (c.answered == 0) ++silent;
      worst = std::max(worst, c.worst_ms);
    }
  };
  int w_starved = 0, w_silent = 0, r_starved = 0, r_silent = 0;
  double w_worst = 0, r_worst = 0;
  merge(workers, w_starved, w_silent, w_worst);
  merge(readers, r_starved, r_silent, r_worst);
  int errors = 0;
  for (const auto& [name, k] : all) {
    std::printf(
        "  %-10s %7zu req %8.1f req/s  p50 %8.2f ms  p99 %8.2f ms  max %8.1f ms  errors %d\n",
        name.c_str(), k.ms.size(), double(k.ms.size()) / wall, pct(k.ms, 0.5), pct(k.ms, 0.99),
        pct(k.ms, 1.0), k.errors);
    errors += k.errors;
  }
  std::printf(
      "  workers: %d, never answered %d, waited > %.0f ms at least once %d (worst %.0f ms)\n",
      o.workers, w_silent, o.starved_ms, w_starved, w_worst);
  std::printf(
      "  readers: %d, never answered %d, waited > %.0f ms at least once %d (worst %.0f ms)\n",
      o.readers, r_silent, o.starved_ms, r_starved, r_worst);
  std::printf("  jobs completed %d in %.1f s; server CPU %.1f s = %.2f cores\n", done_jobs, wall,
              cpu, cpu / wall);
  std::filesystem::remove_all(dir);
  return errors + w_silent + r_silent + w_starved + r_starved ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::string own = std::string(SJ_BINARY_DIR) + "/server/shearjam-server";
  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += std::string(i ? " " : "") + argv[i];
  namespace usage = sj::worker::cli;
  CLI::App app("Runs the same worker + reader load against each server in turn on loopback.",
               "sj_bench_server_capacity");
  usage::configure(app);
  app.add_option("--workers", o.workers, "simulated workers")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(0));
  app.add_option("--readers", o.readers, "dashboard readers")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(0));
  app.add_option("--jobs", o.jobs, "jobs submitted before the load starts")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(0));
  app.add_option("--seconds", o.seconds, "load duration per server")
      ->capture_default_str()
      ->check(usage::finite_number());
  app.add_option("--heartbeat", o.heartbeat, "worker heartbeat period, s")
      ->capture_default_str()
      ->check(usage::finite_number());
  app.add_option("--idle-poll", o.idle_poll, "idle worker poll period, s")
      ->capture_default_str()
      ->check(usage::finite_number());
  app.add_option("--reader-pause", o.reader_pause, "pause between a reader's rounds, s")
      ->capture_default_str()
      ->check(usage::finite_number());
  app.add_option("--starved-ms", o.starved_ms, "latency counted as a starved request, ms")
      ->capture_default_str()
      ->check(usage::finite_number());
  app.add_option("--server", own, "'PATH ARGS' of the server under test")->capture_default_str();
  app.add_option("--compare", o.servers, "'PATH ARGS' of a server to compare with (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  if (const auto rc = usage::parse(app, argc, argv)) return *rc;
  o.servers.insert(o.servers.begin(), own);
  std::printf(
      "machine: %s\ncpu: %s (%u hw threads); load average %s\ncommand: %s\ndate: %s\n",
      sj::bench::shell_output("uname -a").c_str(),
      sj::bench::shell_output("grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'")
          .c_str(),
      std::thread::hardware_concurrency(),
      sj::bench::shell_output("cut -d' ' -f1-3 /proc/loadavg").c_str(), cmd.c_str(),
      sj::bench::shell_output("date -u +%Y-%m-%dT%H:%M:%SZ").c_str());
  std::printf(
      "load: %d workers (heartbeat %.1f s, idle poll %.1f s), %d readers (pause %.1f s), %.0f s\n",
      o.workers, o.heartbeat, o.idle_poll, o.readers, o.reader_pause, o.seconds);
  int rc = 0;
  for (const auto& s : o.servers) rc |= run_one(s, o);
  return rc;
}
