// JSON reply helpers and strict parsing of bodies and query parameters.
#include "server/http_json.hpp"

#include <zlib.h>

#include <charconv>
#include <cmath>

namespace sj::server {

using nlohmann::json;

void reply_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  // Replace, not throw, on invalid UTF-8 from stored text: a reply must always go out.
  res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
}

void close_after_reply(httplib::Response& res) { res.set_header("Connection", "close"); }

namespace {

bool accepts_gzip(const httplib::Request& req) {
  // Tokens of Accept-Encoding, e.g. "gzip, deflate, br" or "gzip;q=1.0"; "gzip;q=0" refuses it.
  const std::string& a = req.get_header_value("Accept-Encoding");
  for (size_t pos = 0; (pos = a.find("gzip", pos)) != std::string::npos; pos += 4) {
    const size_t end = a.find(',', pos);
    const std::string token = a.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    if (token.find("q=0") == std::string::npos || token.find("q=0.") != std::string::npos)
      return true;
  }
  return false;
}

std::optional<std::string> gzip_fast(const std::string& in) {
  z_stream zs{};
  // 15 + 16: a gzip wrapper; level 1: most of the size gain at a fraction of the time.
  if (deflateInit2(&zs, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    return std::nullopt;
  std::string out(deflateBound(&zs, uLong(in.size())), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = uInt(in.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = uInt(out.size());
  const int rc = deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) return std::nullopt;
  return out;
}

}  // namespace

void compress_json_reply(const httplib::Request& req, httplib::Response& res) {
  if (res.get_header_value("Content-Type") != "application/json") return;
  res.set_header("Vary", "Accept-Encoding");
  if (res.body.size() >= 1024 && accepts_gzip(req)) {
    if (auto z = gzip_fast(res.body)) {
      res.body = std::move(*z);
      res.set_header("Content-Encoding", "gzip");
    }
  }
  // set_header appends; the type must be replaced, not doubled.
  res.headers.erase("Content-Type");
  res.set_header("Content-Type", kJsonType);
}

void reply_error(httplib::Response& res, int status, const std::string& message,
                 const std::string& field) {
  reply_json(res, status, {{"error", message}, {"field", field}});
}

void reply_error(httplib::Response& res, int status, const Error& e) {
  reply_error(res, status, e.message, e.field);
}

int json_nesting_depth(const std::string& text, int limit) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > deepest && (deepest = depth) > limit) return deepest;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

Result<json> parse_json_body(const httplib::Request& req) {
  if (json_nesting_depth(req.body, kMaxJsonDepth) > kMaxJsonDepth)
    return Error{"", "request body nests arrays or objects deeper than " +
                         std::to_string(kMaxJsonDepth) + " levels"};
  json j = json::parse(req.body, nullptr, false);
  if (j.is_discarded()) return Error{"", "request body is not valid JSON"};
  return j;
}

Result<std::optional<double>> query_number(const httplib::Request& req, const char* name) {
  if (!req.has_param(name)) return std::optional<double>{};
  const std::string v = req.get_param_value(name);
  if (v.empty()) return std::optional<double>{};
  double d = 0;
  auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), d);
  if (ec != std::errc() || p != v.data() + v.size() || !std::isfinite(d))
    return Error{name, "must be a finite number (got \"" + v + "\")"};
  return std::optional<double>{d};
}

Result<std::optional<int64_t>> query_integer(const httplib::Request& req, const char* name,
                                             int64_t lo, int64_t hi) {
  if (!req.has_param(name)) return std::optional<int64_t>{};
  const std::string v = req.get_param_value(name);
  if (v.empty()) return std::optional<int64_t>{};
  int64_t i = 0;
  auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), i);
  if (ec != std::errc() || p != v.data() + v.size() || i < lo || i > hi)
    return Error{name, "must be an integer in [" + std::to_string(lo) + ", " +
                           std::to_string(hi) + "] (got \"" + v + "\")"};
  return std::optional<int64_t>{i};
}

std::optional<std::string> query_string(const httplib::Request& req, const char* name) {
  if (!req.has_param(name)) return std::nullopt;
  std::string v = req.get_param_value(name);
  if (v.empty()) return std::nullopt;
  return v;
}

std::optional<int64_t> path_id(const httplib::Request& req) {
  if (req.matches.size() < 2) return std::nullopt;
  const std::string s = req.matches[1];
  int64_t id = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), id);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return id;
}

}  // namespace sj::server
