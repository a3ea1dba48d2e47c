// Token and Host/Origin checks (server/access.hpp).
#include "server/access.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>

namespace sj::server {
namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// "name:port", "[v6]:port" or "name" -> the host part, lowercased, without a trailing dot.
std::string host_part(const std::string& authority) {
  std::string h = lower(authority);
  if (!h.empty() && h.front() == '[') {
    const auto close = h.find(']');
    h = close == std::string::npos ? h.substr(1) : h.substr(1, close - 1);
  } else if (const auto colon = h.find(':'); colon != std::string::npos &&
                                             h.find(':', colon + 1) == std::string::npos) {
    h = h.substr(0, colon);
  }
  if (!h.empty() && h.back() == '.') h.pop_back();
  return h;
}

bool is_ip_literal(const std::string& h) {
  unsigned char buf[16];
  return inet_pton(AF_INET, h.c_str(), buf) == 1 || inet_pton(AF_INET6, h.c_str(), buf) == 1;
}

}  // namespace

RouteClass route_class(const std::string& path) {
  return path.rfind("/api/worker/", 0) == 0 ? RouteClass::kWorker : RouteClass::kSubmit;
}

bool is_protected(const AccessTokens& t, RouteClass c) {
  return !t.admin.empty() || !(c == RouteClass::kWorker ? t.worker : t.submit).empty();
}

bool bearer_matches(const std::string& header, const std::string& token) {
  if (token.empty()) return false;
  const std::string want = "Bearer " + token;
  if (header.size() != want.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < want.size(); ++i) diff |= static_cast<unsigned char>(header[i] ^ want[i]);
  return diff == 0;
}

std::optional<Error> check_token(const AccessTokens& t, RouteClass c,
                                 const std::string& authorization) {
  if (!is_protected(t, c)) return std::nullopt;
  const std::string& own = c == RouteClass::kWorker ? t.worker : t.submit;
  // Both compared, so the time taken does not tell which token a guess came close to.
  const bool admin = bearer_matches(authorization, t.admin);
  const bool mine = bearer_matches(authorization, own);
  if (admin || mine) return std::nullopt;
  const char* which = c == RouteClass::kWorker ? "the worker or admin token"
                                               : "the submit or admin token";
  return Error{"Authorization",
               std::string("this server needs Authorization: Bearer <token> (") + which + ")"};
}

bool is_loopback_address(const std::string& host) {
  const std::string h = host_part(host);
  if (h == "localhost" || h == "::1") return true;
  in_addr a{};
  return inet_pton(AF_INET, h.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

namespace {

bool allows_any(const HostPolicy& p) {
  return std::find(p.allowed_hosts.begin(), p.allowed_hosts.end(), "*") != p.allowed_hosts.end();
}

bool is_allowed_name(const HostPolicy& p, const std::string& h) {
  for (const auto& a : p.allowed_hosts)
    if (h == host_part(a)) return true;
  return false;
}

}  // namespace

std::optional<Error> check_host(const HostPolicy& p, const std::string& host_header) {
  if (host_header.empty() || allows_any(p)) return std::nullopt;
  const std::string h = host_part(host_header);
  const std::string bound = host_part(p.bound_host);
  // An IP literal cannot be rebound: only a DNS name the attacker controls can.
  const bool ok = is_ip_literal(h) || h == "localhost" || h.ends_with(".localhost") ||
                  (!bound.empty() && h == bound) ||
                  (!p.machine_name.empty() && h == lower(p.machine_name)) || is_allowed_name(p, h);
  if (ok) return std::nullopt;
  return Error{"Host", "Host '" + host_header +
                           "' is not a name of this server (start it with --allowed-host " + h +
                           " if it is)"};
}

std::optional<Error> check_origin(const HostPolicy& p, const std::string& host_header,
                                  const std::string& origin_header) {
  if (origin_header.empty() || allows_any(p)) return std::nullopt;
  // "null" (sandboxed frames, file://) has no authority and is never same-origin.
  const auto scheme_end = origin_header.find("://");
  const std::string authority =
      scheme_end == std::string::npos ? "" : lower(origin_header.substr(scheme_end + 3));
  if (!authority.empty() && (authority == lower(host_header) || is_allowed_name(p, host_part(authority))))
    return std::nullopt;
  return Error{"Origin",
               "cross-site request refused (Origin '" + origin_header + "' is not this server)"};
}

}  // namespace sj::server
