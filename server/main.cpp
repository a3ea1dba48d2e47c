// shearjam-server: open the data directory and its SQLite store, start the lease reaper and the
// fit service, serve HTTP until SIGINT/SIGTERM. One catch at this process boundary.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/spec/job_spec.hpp"
#include "server/app.hpp"
#include "server/fit_service.hpp"
#include "server/periodic_task.hpp"
#include "server/server_options.hpp"
#include "server/store/backup.hpp"
#include "server/store/sqlite_job_store.hpp"

namespace {

httplib::Server* g_server = nullptr;

void on_signal(int) {
  if (g_server) g_server->stop();
}

std::string read_token(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read --token-file " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string t = ss.str();
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
  while (!t.empty() && std::isspace(static_cast<unsigned char>(t.front()))) t.erase(0, 1);
  if (t.empty()) throw std::runtime_error("--token-file " + path + " is empty");
  return t;
}

int serve(const sj::server::ServerOptions& o) {
  using namespace sj::server;
  std::filesystem::create_directories(o.data_dir);
  AppOptions app_opt;
  if (!o.token_file.empty()) app_opt.token = read_token(o.token_file);
  app_opt.web_root = o.web_root;
  app_opt.http_threads = o.http_threads;
  app_opt.log_requests = o.log_requests;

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
    std::fprintf(stderr, "shearjam-server: removed %d stray temporary and %d stale staged files\n",
                 blobs.removed_at_start(), stale);
  FitServiceOptions fo;
  fo.debounce_seconds = o.fit_debounce;
  fo.max_wait_seconds = o.fit_max_wait;
  fo.auto_bootstrap = o.auto_bootstrap;
  FitService fits(store, fo);
  ServiceContext ctx{store, blobs, o.limits, o.lease_seconds, &fits};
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
  std::fprintf(stderr, "shearjam-server: listening on http://%s:%d (data %s%s)\n", o.host.c_str(),
               port, o.data_dir.c_str(), app_opt.token.empty() ? "" : ", token required");
  g_server = &svr;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  svr.listen_after_bind();
  g_server = nullptr;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  auto parsed = sj::server::parse_server_args(argc, argv);
  if (!parsed) {
    std::fprintf(stderr, "shearjam-server: %s\n", parsed.error().to_string().c_str());
    return 2;
  }
  if (parsed.value().help) {
    std::fputs(sj::server::kServerUsage, stdout);
    return 0;
  }
  try {
    const auto& o = parsed.value();
    if (!o.backup_file.empty()) {
      sj::server::backup_database(o.data_dir + "/shearjam.sqlite", o.backup_file);
      std::fprintf(stderr, "shearjam-server: backed up %s/shearjam.sqlite to %s\n",
                   o.data_dir.c_str(), o.backup_file.c_str());
      return 0;
    }
    return serve(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shearjam-server: %s\n", e.what());
    return 1;
  }
}
