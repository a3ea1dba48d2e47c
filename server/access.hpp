// Who may change state: bearer tokens per route class (admin, worker, submit) and the Host/Origin
// checks that keep web pages on other sites, or DNS names rebound to this server, from driving it
// through a browser (docs/service.md "Security"). Pure functions of headers: tested directly.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "common/util/result.hpp"

namespace sj::server {

// Empty string: that token is not configured. `admin` is accepted on every route.
struct AccessTokens {
  std::string admin, worker, submit;
};

// /api/worker/* (the lease protocol) or everything else that changes state (submit, cancel,
// requeue, fits).
enum class RouteClass { kWorker, kSubmit };
RouteClass route_class(const std::string& path);

// A class is protected when some token is accepted on it; an unprotected class is open to anyone
// who can reach the port.
bool is_protected(const AccessTokens& t, RouteClass c);

// Constant-time comparison of an Authorization header against "Bearer <token>".
bool bearer_matches(const std::string& header, const std::string& token);

// nullopt: the request may go on; otherwise the 401 to send (field "Authorization").
std::optional<Error> check_token(const AccessTokens& t, RouteClass c,
                                 const std::string& authorization);

// Addresses that only this machine can reach (127.0.0.0/8, ::1, localhost).
bool is_loopback_address(const std::string& host);

struct HostPolicy {
  std::string bound_host;                  // --host
  std::vector<std::string> allowed_hosts;  // --allowed-host ("*": any)
  std::string machine_name;                // gethostname(): what a LAN client may type
};

// DNS rebinding: the Host header must name this server (localhost names, an IP literal, the
// bound address, the machine's name or an --allowed-host). Needed where a route takes no token:
// a rebound page cannot know a token, so a valid one already proves the caller is not such a
// page. nullopt: allowed; otherwise the 403 (field "Host"). An empty header (no browser) passes.
std::optional<Error> check_host(const HostPolicy& p, const std::string& host_header);

// Cross-site requests: an Origin, when the browser sends one, must be the Host the request went
// to (the page came from this server) or an --allowed-host (a trusted proxy's public name).
// nullopt: allowed; otherwise the 403 (field "Origin").
std::optional<Error> check_origin(const HostPolicy& p, const std::string& host_header,
                                  const std::string& origin_header);

}  // namespace sj::server
