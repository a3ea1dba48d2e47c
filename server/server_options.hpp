// Command line of shearjam-server: every flag with its default (docs/service.md "Running").
#pragma once
#include <string>

#include "common/util/result.hpp"
#include "server/handlers/service_context.hpp"

namespace sj::server {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                   // 0: any free port (see port_file)
  std::string port_file;             // write the bound port here once listening
  std::string data_dir = "shearjam-data";
  std::string token_file;
  std::string web_root;
  double lease_seconds = 60;
  int max_attempts = 3;
  double fit_debounce = 5;
  double fit_max_wait = 60;  // a refit runs at the latest this long after the first new point
  int auto_bootstrap = 0;    // resamples of each automatic refit (0: none)
  int http_threads = 32;
  bool log_requests = false;
  std::string backup_file;  // --backup FILE: copy the database there and exit
  ServiceLimits limits;
  bool help = false;
};

extern const char* const kServerUsage;

// Errors name the flag (field "--port").
Result<ServerOptions> parse_server_args(int argc, char** argv);

}  // namespace sj::server
