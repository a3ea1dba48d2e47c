// `shearjam-worker --server URL [--token-file F] [--threads T] [--once] ...`: work a server's
// queue (docs/service.md). Flags parsed here; the loop is poll_loop.cpp.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "worker/commands.hpp"
#include "worker/runner/args.hpp"
#include "worker/service/poll_loop.hpp"

namespace sj::worker {
namespace {

const char* kServeUsage =
    "usage: shearjam-worker --server URL [--token-file F] [--threads T] [--once]\n"
    "                       [--checkpoint-interval 300] [--heartbeat 2] [--idle-poll 2]\n"
    "                       [--name NAME] [--scratch DIR]\n"
    "Claims jobs from a shearjam-server over HTTP and runs them (docs/service.md).\n"
    "  --once                 exit after one job, or at once when the queue is empty\n"
    "  --checkpoint-interval  seconds between checkpoint uploads (resume after a lost worker)\n"
    "  --heartbeat            longest gap between heartbeats (also 4 per lease)\n";

int usage_error(const Error& e) {
  std::fprintf(stderr, "shearjam-worker: %s\n", e.to_string().c_str());
  return 2;
}

std::optional<std::string> read_token(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  std::string t = ss.str();
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.erase(0, 1);
  return t;
}

}  // namespace

int cmd_serve(int argc, char** argv) {
  auto parsed = parse_args(argc, argv,
                           {"--server", "--token-file", "--threads", "--checkpoint-interval",
                            "--heartbeat", "--idle-poll", "--name", "--scratch"},
                           {"--help", "--once"});
  if (!parsed) return usage_error(parsed.error());
  const ParsedArgs& a = parsed.value();
  if (a.has("--help")) {
    std::fputs(kServeUsage, stdout);
    return 0;
  }
  if (!a.positional.empty())
    return usage_error(Error{"", "unexpected argument '" + a.positional[0] + "'"});
  WorkerOptions o;
  auto url = a.value("--server");
  if (!url || url->empty()) return usage_error(Error{"--server", "is required (http://HOST:PORT)"});
  o.server_url = *url;
  if (auto f = a.value("--token-file")) {
    auto t = read_token(*f);
    if (!t || t->empty()) return usage_error(Error{"--token-file", "cannot read a token from " + *f});
    o.token = *t;
  }
  if (auto t = a.value("--threads")) {
    auto v = parse_int_arg("--threads", *t, 1, 1024);
    if (!v) return usage_error(v.error());
    o.threads = int(v.value());
  }
  struct Num { const char* flag; double* dst; double lo, hi; };
  for (const Num& n : {Num{"--checkpoint-interval", &o.checkpoint_interval, 0.01, 1e7},
                       Num{"--heartbeat", &o.heartbeat_max, 0.05, 1e5},
                       Num{"--idle-poll", &o.idle_poll, 0.01, 1e5}}) {
    if (auto t = a.value(n.flag)) {
      auto v = parse_double_arg(n.flag, *t);
      if (!v) return usage_error(v.error());
      if (v.value() < n.lo || v.value() > n.hi)
        return usage_error(Error{n.flag, "must be in [" + std::to_string(n.lo) + ", " +
                                             std::to_string(n.hi) + "]"});
      *n.dst = v.value();
    }
  }
  o.once = a.has("--once");
  char host[256] = "worker";
  gethostname(host, sizeof host - 1);
  o.name = a.value("--name").value_or(std::string(host) + ":" + std::to_string(getpid()));
  o.scratch_dir = a.value("--scratch").value_or("");
  try {
    return run_worker(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shearjam-worker: %s\n", e.what());
    return 1;
  }
}

}  // namespace sj::worker
