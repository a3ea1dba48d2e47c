// Flag parsing for shearjam-server: strict numbers, a one-line error naming the flag.
#include "server/server_options.hpp"

#include <charconv>
#include <cmath>
#include <functional>
#include <map>

#ifndef SJ_DEFAULT_WEB_ROOT
#define SJ_DEFAULT_WEB_ROOT "web-ui"
#endif

namespace sj::server {

const char* const kServerUsage =
    "usage: shearjam-server [--host 127.0.0.1] [--port 8080] [--data DIR] [--token-file F]\n"
    "                       [--web-root DIR] [--lease-seconds 60] [--max-attempts 3]\n"
    "                       [--max-body-bytes 16777216] [--max-upload-bytes 1073741824]\n"
    "                       [--max-n 200000] [--max-strain 1000] [--max-batch 10000]\n"
    "                       [--fit-debounce 5] [--fit-max-wait 60] [--auto-bootstrap 0]\n"
    "                       [--http-threads 32] [--port-file F] [--log]\n"
    "       shearjam-server --data DIR --backup FILE   (online copy of DIR's database, then exit)\n"
    "Serves the shearjam job queue, results and fits over HTTP (docs/service.md).\n"
    "Data (SQLite file + HDF5 results) lives in DIR (default ./shearjam-data).\n";

namespace {

template <typename T>
std::optional<Error> number(const std::string& flag, const std::string& text, T& out, double lo,
                            double hi) {
  T v{};
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size() || !std::isfinite(double(v)) ||
      double(v) < lo || double(v) > hi) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "must be a number in [%g, %g] (got \"%s\")", lo, hi,
                  text.c_str());
    return Error{flag, buf};
  }
  out = v;
  return std::nullopt;
}

}  // namespace

Result<ServerOptions> parse_server_args(int argc, char** argv) {
  ServerOptions o;
  o.web_root = SJ_DEFAULT_WEB_ROOT;
  using Setter = std::function<std::optional<Error>(const std::string&)>;
  const std::map<std::string, Setter> flags = {
      {"--host", [&](const std::string& v) { o.host = v; return std::optional<Error>{}; }},
      {"--port", [&](const std::string& v) { return number("--port", v, o.port, 0, 65535); }},
      {"--port-file", [&](const std::string& v) { o.port_file = v; return std::optional<Error>{}; }},
      {"--data", [&](const std::string& v) { o.data_dir = v; return std::optional<Error>{}; }},
      {"--backup", [&](const std::string& v) { o.backup_file = v; return std::optional<Error>{}; }},
      {"--token-file", [&](const std::string& v) { o.token_file = v; return std::optional<Error>{}; }},
      {"--web-root", [&](const std::string& v) { o.web_root = v; return std::optional<Error>{}; }},
      {"--lease-seconds",
       [&](const std::string& v) { return number("--lease-seconds", v, o.lease_seconds, 0.1, 1e6); }},
      {"--max-attempts",
       [&](const std::string& v) { return number("--max-attempts", v, o.max_attempts, 1, 1000); }},
      {"--fit-debounce",
       [&](const std::string& v) { return number("--fit-debounce", v, o.fit_debounce, 0, 1e5); }},
      {"--fit-max-wait",
       [&](const std::string& v) { return number("--fit-max-wait", v, o.fit_max_wait, 0, 1e6); }},
      {"--auto-bootstrap",
       [&](const std::string& v) {
         return number("--auto-bootstrap", v, o.auto_bootstrap, 0, 10000);
       }},
      {"--http-threads",
       [&](const std::string& v) { return number("--http-threads", v, o.http_threads, 1, 1024); }},
      {"--max-body-bytes",
       [&](const std::string& v) {
         return number("--max-body-bytes", v, o.limits.max_body_bytes, 1024, 1e12);
       }},
      {"--max-upload-bytes",
       [&](const std::string& v) {
         return number("--max-upload-bytes", v, o.limits.max_upload_bytes, 1024, 1e13);
       }},
      {"--max-n", [&](const std::string& v) { return number("--max-n", v, o.limits.max_n, 4, 1e9); }},
      {"--max-strain",
       [&](const std::string& v) { return number("--max-strain", v, o.limits.max_strain, 0, 1e9); }},
      {"--max-batch",
       [&](const std::string& v) { return number("--max-batch", v, o.limits.max_batch, 1, 1e7); }},
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      o.help = true;
      return o;
    }
    if (a == "--log") {
      o.log_requests = true;
      continue;
    }
    auto it = flags.find(a);
    if (it == flags.end()) return Error{a, "unknown option (try --help)"};
    if (i + 1 >= argc) return Error{a, "needs a value"};
    if (auto e = it->second(argv[++i])) return *e;
  }
  return o;
}

}  // namespace sj::server
