// Server-wide behaviour that is not one endpoint: auth, JSON errors, static files, thread pool.
#include "server/app.hpp"

#include <cstdio>
#include <filesystem>

#include "server/http_json.hpp"
#include "server/routes.hpp"

namespace sj::server {

bool bearer_matches(const std::string& header, const std::string& token) {
  const std::string want = "Bearer " + token;
  if (header.size() != want.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < want.size(); ++i) diff |= static_cast<unsigned char>(header[i] ^ want[i]);
  return diff == 0;
}

App::App(ServiceContext& ctx, AppOptions options) : ctx_(ctx), opt_(std::move(options)) {
  const int threads = opt_.http_threads;
  svr_.new_task_queue = [threads] { return new httplib::ThreadPool(size_t(threads)); };
  // Without it, Nagle + delayed ACK add ~40 ms to every small keep-alive reply.
  svr_.set_tcp_nodelay(true);
  // httplib's default also sets SO_REUSEPORT, which lets a second server bind the same port and
  // silently take half the requests (with its own database). SO_REUSEADDR alone: a busy port
  // makes the second server fail to start.
  svr_.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<const void*>(&yes), sizeof(yes));
  });
  // httplib rejects bodies past this with 413 before a handler runs; handlers then apply the
  // smaller per-endpoint limits (JSON bodies vs. HDF5 uploads).
  svr_.set_payload_max_length(std::max(ctx_.limits.max_upload_bytes, ctx_.limits.max_body_bytes));

  svr_.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    const bool changes_state = req.method != "GET" && req.method != "HEAD";
    if (opt_.token.empty() || !changes_state) return httplib::Server::HandlerResponse::Unhandled;
    if (bearer_matches(req.get_header_value("Authorization"), opt_.token))
      return httplib::Server::HandlerResponse::Unhandled;
    reply_error(res, 401, "this server needs Authorization: Bearer <token> for " + req.method,
                "Authorization");
    return httplib::Server::HandlerResponse::Handled;
  });
  svr_.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;  // a handler already said why
    std::string msg = res.status == 404 ? "no such endpoint: " + req.method + " " + req.path
                      : res.status == 413 ? "request body too large"
                                          : "HTTP " + std::to_string(res.status);
    reply_error(res, res.status, msg);
  });
  svr_.set_exception_handler([](const httplib::Request&, httplib::Response& res,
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
    std::fprintf(stderr, "shearjam-server: %s\n", msg.c_str());
    reply_error(res, 500, msg);
  });
  if (opt_.log_requests) {
    svr_.set_logger([](const httplib::Request& req, const httplib::Response& res) {
      std::fprintf(stderr, "%s %s -> %d\n", req.method.c_str(), req.path.c_str(), res.status);
    });
  }
  register_routes(svr_, ctx_);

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
