// shearjam-server: open the data directory and its SQLite store, start the lease reaper and the
// fit service, serve HTTP until SIGINT/SIGTERM. One catch at this process boundary.
#include <malloc.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/spec/job_spec.hpp"
#include "common/util/log.hpp"
#include "server/app.hpp"
#include "server/fit_service.hpp"
#include "server/periodic_task.hpp"
#include "server/read_cache.hpp"
#include "server/server_options.hpp"
#include "server/store/backup.hpp"
#include "server/store/sqlite_job_store.hpp"

namespace {

httplib::Server* g_server = nullptr;

void on_signal(int) {
  if (g_server) g_server->stop();
}

// The file's content, whitespace trimmed; "" for no file. Errors name the flag, never the token.
std::string read_token(const std::string& path, const char* flag) {
  if (path.empty()) return "";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(std::string("cannot read ") + flag + " " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string t = ss.str();
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.erase(0, 1);
  if (t.empty()) throw std::runtime_error(std::string(flag) + " " + path + " is empty");
  return t;
}

std::string machine_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

int serve(const sj::server::ServerOptions& o) {
  using namespace sj::server;
  AppOptions app_opt;
  app_opt.tokens.admin = read_token(o.token_file, "--token-file");
  app_opt.tokens.worker = read_token(o.worker_token_file, "--worker-token-file");
  app_opt.tokens.submit = read_token(o.submit_token_file, "--submit-token-file");
  const bool all_protected = is_protected(app_opt.tokens, RouteClass::kWorker) &&
                             is_protected(app_opt.tokens, RouteClass::kSubmit);
  if (!is_loopback_address(o.host) && !all_protected && !o.insecure) {
    spdlog::error(
        "refusing to listen on {} with routes that need no token: give --token-file (or "
        "--worker-token-file and --submit-token-file), or --insecure if the network is trusted",
        o.host);
    return 2;
  }
  app_opt.hosts = {o.host, o.allowed_hosts, machine_name()};
  app_opt.web_root = o.web_root;
  app_opt.http_threads = o.http_threads;
  app_opt.keep_alive_seconds = o.keep_alive_seconds;
  app_opt.keep_alive_max = o.keep_alive_max;
  app_opt.log_requests = o.log_requests;

  std::filesystem::create_directories(o.data_dir);
  SqliteStoreOptions so;
  so.path = o.data_dir + "/shearjam.sqlite";
  so.lease_seconds = o.lease_seconds;
  so.max_attempts = o.max_attempts;
  so.engine_version = sj::spec::engine_version();
  BlobStore blobs(o.data_dir);  // first: it names the directory when that is not writable
  SqliteJobStore store(so);
  // Staged results whose lease is gone can never be completed (BlobStore already removed the
  // half-written temporaries).
  const int stale = blobs.remove_staged_unless([&store](int64_t id, const std::string& token) {
    return store.check_lease(id, token) == LeaseState::kOk;
  });
  if (stale + blobs.removed_at_start() > 0)
    spdlog::info("removed {} stray temporary and {} stale staged files", blobs.removed_at_start(),
                 stale);
  ReadCache cache;
  FitServiceOptions fo;
  fo.debounce_seconds = o.fit_debounce;
  fo.max_wait_seconds = o.fit_max_wait;
  fo.auto_bootstrap = o.auto_bootstrap;
  fo.on_fit_saved = [&cache] { cache.invalidate(); };
  FitService fits(store, fo);
  ServiceContext ctx{store, blobs, o.limits, o.lease_seconds, &fits, &cache};
  App app(ctx, app_opt);

  // Expired leases are also reclaimed at every claim; this makes them visible as "queued" (or
  // "failed") promptly even when no worker is asking.
  PeriodicTask reaper(std::min(1.0, o.lease_seconds / 4), [&store] { store.requeue_expired(); });
  fits.start();

  auto& svr = app.server();
  int port = o.port;
  if (port == 0) {
    port = svr.bind_to_any_port(o.host);
  } else if (!svr.bind_to_port(o.host, port)) {
    port = -1;
  }
  if (port < 0) throw std::runtime_error("cannot listen on " + o.host + ":" + std::to_string(o.port));
  if (!o.port_file.empty()) {
    std::ofstream pf(o.port_file + ".tmp");
    pf << port << "\n";
    pf.close();
    std::filesystem::rename(o.port_file + ".tmp", o.port_file);
  }
  auto guard = [&](RouteClass c) { return is_protected(app_opt.tokens, c) ? "token" : "open"; };
  spdlog::info("listening on http://{}:{} (data {}; worker routes {}, submit routes {}; {} threads)",
               o.host, port, o.data_dir, guard(RouteClass::kWorker), guard(RouteClass::kSubmit),
               o.http_threads);
  g_server = &svr;
  // httplib writes with send(2) without MSG_NOSIGNAL: a client that hangs up while its reply is
  // being written would otherwise kill the server with SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  svr.listen_after_bind();
  g_server = nullptr;
  spdlog::info("stopped");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // glibc's default of 8 arenas per core made RSS grow with the stored jobs under 384 HTTP threads
  // (193 MB against 58 MB with one arena at 3000 jobs, bench/soak); two keep allocation contention low.
  mallopt(M_ARENA_MAX, 2);
  sj::log::init("shearjam-server");
  sj::server::ServerOptions options;
  CLI::App cli("shearjam-server", "shearjam-server");
  sj::server::add_server_options(cli, options);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    spdlog::error("{} (try --help)", e.what());
    return 2;
  }
  try {
    if (!options.backup_file.empty()) {
      sj::server::backup_database(options.data_dir + "/shearjam.sqlite", options.backup_file);
      spdlog::info("backed up {}/shearjam.sqlite to {}", options.data_dir, options.backup_file);
      return 0;
    }
    return serve(options);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
