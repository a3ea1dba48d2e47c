// App: the configured httplib::Server: thread pool and keep-alive, JSON error and exception
// replies, the access checks (tokens, Host, Origin) and early size checks on state-changing
// calls, the routes, and the dashboard's static files at /.
#pragma once
#include <httplib.h>

#include <string>

#include "server/access.hpp"
#include "server/handlers/service_context.hpp"

namespace sj::server {

struct AppOptions {
  AccessTokens tokens;   // all empty: no authentication
  HostPolicy hosts;
  std::string web_root;  // served at /; absent directory: / answers 404 with a JSON note
  int http_threads = 384;
  int keep_alive_seconds = 2;
  int keep_alive_max = 100;
  bool log_requests = false;
};

class App {
 public:
  App(ServiceContext& ctx, AppOptions options);
  httplib::Server& server() { return svr_; }
  bool web_root_mounted() const { return mounted_; }

 private:
  ServiceContext& ctx_;
  AppOptions opt_;
  httplib::Server svr_;
  bool mounted_ = false;
};

}  // namespace sj::server
