// JSON replies and request parsing shared by all handlers: every error is {"error", "field"}.
#pragma once
#include <httplib.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/util/result.hpp"

namespace sj::server {

void reply_json(httplib::Response& res, int status, const nlohmann::json& body);
void reply_error(httplib::Response& res, int status, const std::string& message,
                 const std::string& field = "");
void reply_error(httplib::Response& res, int status, const Error& e);

// For a reply sent with the request body (partly) unread: tells the client to close the
// connection, so the unread bytes are never taken for its next request. (cpp-httplib reads on
// and discards them as a malformed request; well-behaved clients have hung up by then.)
void close_after_reply(httplib::Response& res);

// JSON replies leave as "application/json; charset=utf-8", which cpp-httplib does not compress
// itself (it would use brotli at its highest quality: milliseconds per reply); bodies of 1 KiB or
// more go out gzipped at level 1 when the client accepts gzip.
inline constexpr const char* kJsonType = "application/json; charset=utf-8";
void compress_json_reply(const httplib::Request& req, httplib::Response& res);

// Deepest nesting of arrays and objects a request body may have. Checked by a linear scan before
// parsing: a body of a few hundred thousand brackets would otherwise exhaust the parser's (and the
// destructor's) stack and take the server down.
inline constexpr int kMaxJsonDepth = 64;

// Nesting depth of JSON text (brackets outside strings); stops counting past `limit`.
int json_nesting_depth(const std::string& text, int limit);

// The body as JSON: Error for invalid JSON or nesting deeper than kMaxJsonDepth.
Result<nlohmann::json> parse_json_body(const httplib::Request& req);

// Query parameters, each validated; an absent parameter gives nullopt.
Result<std::optional<double>> query_number(const httplib::Request& req, const char* name);
Result<std::optional<int64_t>> query_integer(const httplib::Request& req, const char* name,
                                             int64_t lo, int64_t hi);
std::optional<std::string> query_string(const httplib::Request& req, const char* name);

// The {id} of a route like /api/jobs/(\d+); nullopt if it does not fit an int64.
std::optional<int64_t> path_id(const httplib::Request& req);

}  // namespace sj::server
