// App: the configured httplib::Server: JSON error and exception replies, bearer-token check on
// state-changing calls, the routes, and the dashboard's static files at /.
#pragma once
#include <httplib.h>

#include <string>

#include "server/handlers/service_context.hpp"

namespace sj::server {

struct AppOptions {
  std::string token;     // empty: no authentication
  std::string web_root;  // served at /; absent directory: / answers 404 with a JSON note
  int http_threads = 32;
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

// Constant-time comparison of an Authorization header against "Bearer <token>".
bool bearer_matches(const std::string& header, const std::string& token);

}  // namespace sj::server
