// Command line of shearjam-server (CLI11): every flag with its default (docs/service.md "Running").
#pragma once
#include <string>
#include <vector>

#include "server/handlers/service_context.hpp"

namespace CLI {
class App;
}

namespace sj::server {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                   // 0: any free port (see port_file)
  std::string port_file;             // write the bound port here once listening
  std::string data_dir = "shearjam-data";
  std::string token_file;            // admin token: every state-changing route
  std::string worker_token_file;     // also accepted on /api/worker/*
  std::string submit_token_file;     // also accepted on the other state-changing routes
  std::vector<std::string> allowed_hosts;  // Host names accepted beside localhost and IP literals
  bool insecure = false;             // allow a non-loopback bind with routes open to anyone
  std::string web_root;
  double lease_seconds = 60;
  int max_attempts = 3;
  double fit_debounce = 5;
  double fit_max_wait = 60;  // a refit runs at the latest this long after the first new point
  int auto_bootstrap = 0;    // resamples of each automatic refit (0: none)
  // One thread holds one connection for as long as it stays open, so the pool bounds the number
  // of clients served at once (docs/service.md "Capacity").
  int http_threads = 384;
  int keep_alive_seconds = 2;      // an idle keep-alive connection gives its thread back after this
  int keep_alive_max = 100;       // requests per connection before the server closes it
  bool log_requests = false;
  std::string backup_file;  // --backup FILE: copy the database there and exit
  ServiceLimits limits;
};

// Declares every option of shearjam-server on `app`, writing into `o` (one line per option).
void add_server_options(CLI::App& app, ServerOptions& o);

}  // namespace sj::server
