// Server-wide behaviour that is not one endpoint: access checks, JSON errors, static files,
// thread pool and keep-alive.
#include "server/app.hpp"

#include <spdlog/spdlog.h>

#include <charconv>
#include <filesystem>

#include "server/http_json.hpp"
#include "server/route_table.hpp"
#include "server/routes.hpp"

namespace sj::server {
namespace {

bool changes_state(const std::string& method) {
  return method != "GET" && method != "HEAD" && method != "OPTIONS";
}

bool known_method(const std::string& m) {
  return m == "GET" || m == "HEAD" || m == "POST" || m == "PUT" || m == "PATCH" ||
         m == "DELETE" || m == "OPTIONS";
}

}  // namespace

App::App(ServiceContext& ctx, AppOptions options) : ctx_(ctx), opt_(std::move(options)) {
  // cpp-httplib serves a connection on one pool thread from accept until it closes, idle
  // keep-alive waits included: the pool bounds the clients served at once, the keep-alive
  // timeout how long an idle one keeps its thread (docs/service.md "Capacity").
  const int threads = opt_.http_threads;
  svr_.new_task_queue = [threads] { return new httplib::ThreadPool(size_t(threads)); };
  svr_.set_keep_alive_timeout(opt_.keep_alive_seconds);
  svr_.set_keep_alive_max_count(size_t(opt_.keep_alive_max));
  // Without it, Nagle + delayed ACK add ~40 ms to every small keep-alive reply.
  svr_.set_tcp_nodelay(true);
  // httplib's default also sets SO_REUSEPORT, which lets a second server bind the same port and
  // silently take half the requests (with its own database). SO_REUSEADDR alone: a busy port
  // makes the second server fail to start.
  svr_.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<const void*>(&yes), sizeof(yes));
  });
  // A declared Content-Length past every limit is refused before a byte is read; the routes'
  // counting receivers (route_table.hpp) bound chunked and length-less bodies.
  svr_.set_payload_max_length(std::max(ctx_.limits.max_upload_bytes, ctx_.limits.max_body_bytes));

  svr_.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    using R = httplib::Server::HandlerResponse;
    if (!known_method(req.method)) {
      reply_error(res, 405, "method " + req.method + " is not served here");
      close_after_reply(res);
      return R::Handled;
    }
    if (!changes_state(req.method)) return R::Unhandled;
    // Every refusal below leaves the body unread.
    const auto refuse = [&res](int status, const Error& e) {
      reply_error(res, status, e);
      close_after_reply(res);
      return R::Handled;
    };
    const RouteClass route = route_class(req.path);
    const std::string& host = req.get_header_value("Host");
    auto refused = check_origin(opt_.hosts, host, req.get_header_value("Origin"));
    if (!refused && !is_protected(opt_.tokens, route)) refused = check_host(opt_.hosts, host);
    if (refused) return refuse(403, *refused);
    if (auto e = check_token(opt_.tokens, route, req.get_header_value("Authorization")))
      return refuse(401, *e);
    const size_t limit = req.method == "PUT" ? ctx_.limits.max_upload_bytes
                                             : ctx_.limits.max_body_bytes;
    const std::string& len = req.get_header_value("Content-Length");
    uint64_t n = 0;
    auto [p, ec] = std::from_chars(len.data(), len.data() + len.size(), n);
    if (!len.empty() && ec == std::errc() && p == len.data() + len.size() && n > limit)
      return refuse(413, Error{"", "request body of " + len + " bytes exceeds the limit of " +
                                       std::to_string(limit) + " bytes (" +
                                       (req.method == "PUT" ? "--max-upload-bytes"
                                                            : "--max-body-bytes") +
                                       ")"});
    return R::Unhandled;
  });
  svr_.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;  // a handler already said why
    std::string msg = res.status == 404 ? "no such endpoint: " + req.method + " " + req.path
                      : res.status == 413 ? "request body too large"
                                          : "HTTP " + std::to_string(res.status);
    reply_error(res, res.status, msg);
  });
  svr_.set_exception_handler([](const httplib::Request& req, httplib::Response& res,
                                std::exception_ptr ep) {
    std::string msg = "internal error";
    try {
      std::rethrow_exception(ep);
    } catch (const nlohmann::json::type_error& e) {
      // A handler read a field of the wrong type: the request's fault, not the server's.
      return reply_error(res, 400, std::string("a field of the request has the wrong type (") +
                                       e.what() + ")");
    } catch (const std::exception& e) {
      msg = e.what();
    } catch (...) {
    }
    spdlog::error("{} {}: {}", req.method, req.path, msg);
    reply_error(res, 500, msg);
  });
  if (opt_.log_requests) {
    // Method, path (no query) and status: nothing a client sent as a secret.
    svr_.set_logger([](const httplib::Request& req, const httplib::Response& res) {
      if (req.method.empty()) return;  // the unread rest of a refused body, not a request
      spdlog::info("{} {} -> {}", req.method, req.path, res.status);
    });
  }
  RouteTable routes(svr_, ctx_);
  register_routes(routes, ctx_);
  routes.refuse_unrouted_bodies();

  std::error_code ec;
  if (!opt_.web_root.empty() && std::filesystem::is_directory(opt_.web_root, ec)) {
    // cpp-httplib brotli-compresses every text/* body at its highest quality: 4 s for the 1.2 MB
    // Plotly bundle on one core. application/x-javascript is a JavaScript MIME type browsers
    // accept for modules, and httplib leaves it uncompressed.
    svr_.set_file_extension_and_mimetype_mapping("mjs", "application/x-javascript");
    svr_.set_file_extension_and_mimetype_mapping("js", "application/x-javascript");
    mounted_ = svr_.set_mount_point("/", opt_.web_root);
  }
  if (!mounted_) {
    const std::string root = opt_.web_root;
    svr_.Get("/", [root](const httplib::Request&, httplib::Response& res) {
      reply_error(res, 404, "no dashboard here: web root '" + root +
                                "' is not a directory (--web-root); the API is under /api/");
    });
  }
}

}  // namespace sj::server
