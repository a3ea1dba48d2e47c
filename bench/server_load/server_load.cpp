// Bounded load generator for shearjam-server on loopback: J job submissions in batches, then R
// concurrent readers each doing a fixed number of GETs; prints requests/s and p50/p99 latency
// with the machine, command and date (results go to docs/performance.md).
#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

struct Stats {
  std::vector<double> ms;
  int errors = 0;
};

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * double(v.size())))];
}

void report(const char* what, const Stats& s, double wall) {
  std::printf("%-28s %7zu req  %9.1f req/s  p50 %8.2f ms  p99 %8.2f ms  errors %d\n", what,
              s.ms.size(), double(s.ms.size()) / wall, pct(s.ms, 0.50), pct(s.ms, 0.99), s.errors);
}

json job(int i) {
  return {{"phi", 0.80 + 0.0001 * (i % 500)},
          {"gamma_dot", 1e-4},
          {"N", 64},
          {"seed", i / 500},
          {"strain_transient", 0.1},
          {"strain_measure", 0.2},
          {"campaign", "bench"}};
}

}  // namespace

int main(int argc, char** argv) {
  namespace usage = sj::worker::cli;
  CLI::App app("Starts shearjam-server on a free loopback port with a fresh data dir and loads it.",
               "sj_bench_server_load");
  usage::configure(app);
  int n_jobs = 10000, batch = 500, readers = 100, reads = 200;
  std::string server_bin = std::string(SJ_BINARY_DIR) + "/server/shearjam-server";
  app.add_option("--jobs", n_jobs, "jobs to submit")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(0));
  app.add_option("--batch", batch, "jobs per submission")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(1));
  app.add_option("--readers", readers, "concurrent readers")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(0));
  app.add_option("--reads", reads, "reads per reader")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(0));
  app.add_option("--server-bin", server_bin, "shearjam-server executable")->capture_default_str();
  if (const auto rc = usage::parse(app, argc, argv)) return *rc;

  std::string cmd;
  for (int i = 0; i < argc; ++i) cmd += std::string(i ? " " : "") + argv[i];
  std::printf(
      "machine: %s\ncpu: %s (%u hw threads)\ncommand: %s\ndate: %s\n",
      sj::bench::shell_output("uname -a").c_str(),
      sj::bench::shell_output("grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'")
          .c_str(),
      std::thread::hardware_concurrency(), cmd.c_str(),
      sj::bench::shell_output("date -u +%Y-%m-%dT%H:%M:%SZ").c_str());

  const std::string dir = "/tmp/sj-bench-server-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string port_file = dir + "/port";
  pid_t pid = fork();
  if (pid == 0) {
    FILE* f = std::fopen((dir + "/server.log").c_str(), "w");
    if (f) dup2(fileno(f), 2);
    execl(server_bin.c_str(), server_bin.c_str(), "--port", "0", "--port-file", port_file.c_str(),
          "--data", (dir + "/data").c_str(), "--http-threads", "128", "--fit-debounce", "3600",
          (char*)nullptr);
    _exit(127);
  }
  int port = 0;
  for (int i = 0; i < 500 && !port; ++i) {
    std::ifstream in(port_file);
    if (!(in >> port)) port = 0;
    if (!port) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!port) {
    std::fprintf(stderr, "server did not start (%s)\n", server_bin.c_str());
    kill(pid, SIGKILL);
    return 1;
  }

  // Submissions: one client, batches in sequence (a campaign script's pattern).
  Stats sub;
  httplib::Client cli("127.0.0.1", port);
  cli.set_tcp_nodelay(true);
  auto t0 = Clock::now();
  for (int start = 0; start < n_jobs; start += batch) {
    json jobs = json::array();
    for (int i = start; i < std::min(n_jobs, start + batch); ++i) jobs.push_back(job(i));
    const std::string body = json{{"jobs", jobs}}.dump();
    auto a = Clock::now();
    auto r = cli.Post("/api/jobs", body, "application/json");
    sub.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
    if (!r || r->status != 201) ++sub.errors;
  }
  double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  report(("submit batches of " + std::to_string(batch)).c_str(), sub, wall);
  std::printf("%-28s %9.1f jobs/s\n", "  = submission rate", n_jobs / wall);

  // Readers: each its own keep-alive connection, alternating one job and a page of 50.
  std::vector<Stats> per(static_cast<size_t>(readers));
  std::vector<Stats> pages(static_cast<size_t>(readers));
  std::vector<std::thread> threads;
  t0 = Clock::now();
  for (int t = 0; t < readers; ++t) {
    threads.emplace_back([&, t] {
      httplib::Client c("127.0.0.1", port);
      c.set_keep_alive(true);
      c.set_tcp_nodelay(true);
      for (int k = 0; k < reads; ++k) {
        const std::string path =
            k % 2 ? "/api/jobs/" + std::to_string(1 + (t * 7919 + k * 104729) % n_jobs)
                  : "/api/jobs?limit=50&offset=" + std::to_string((t * 50 + k) % n_jobs);
        Stats& into = k % 2 ? per[size_t(t)] : pages[size_t(t)];
        auto a = Clock::now();
        auto r = c.Get(path);
        into.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
        if (!r || r->status != 200) ++into.errors;
      }
    });
  }
  for (auto& th : threads) th.join();
  wall = std::chrono::duration<double>(Clock::now() - t0).count();
  Stats all, one, page;
  for (int t = 0; t < readers; ++t) {
    for (const Stats* s : {&per[size_t(t)], &pages[size_t(t)]}) {
      all.ms.insert(all.ms.end(), s->ms.begin(), s->ms.end());
      all.errors += s->errors;
    }
    one.ms.insert(one.ms.end(), per[size_t(t)].ms.begin(), per[size_t(t)].ms.end());
    page.ms.insert(page.ms.end(), pages[size_t(t)].ms.begin(), pages[size_t(t)].ms.end());
  }
  report((std::to_string(readers) + " concurrent readers").c_str(), all, wall);
  std::printf("  of which GET /api/jobs/{id}:   p50 %8.2f ms  p99 %8.2f ms\n", pct(one.ms, 0.5),
              pct(one.ms, 0.99));
  std::printf("  of which GET /api/jobs?limit=50: p50 %8.2f ms  p99 %8.2f ms\n", pct(page.ms, 0.5),
              pct(page.ms, 0.99));

  kill(pid, SIGTERM);
  int st = 0;
  waitpid(pid, &st, 0);
  std::filesystem::remove_all(dir);
  return sub.errors + all.errors ? 1 : 0;
}
