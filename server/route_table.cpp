// Body limits, reply compression and cache invalidation around every handler (route_table.hpp).
#include "server/route_table.hpp"

#include "server/http_json.hpp"
#include "server/read_cache.hpp"

namespace sj::server {

bool changes_cached_reads(const std::string& path) {
  // Worker calls other than complete (claim, heartbeats, uploads, fail, release) change only
  // running jobs, which the cached reads do not show.
  if (path.rfind("/api/worker/", 0) != 0) return true;
  return path.size() >= 9 && path.compare(path.size() - 9, 9, "/complete") == 0;
}

RouteTable::Handler RouteTable::after(Handler h) {
  // The table is gone once the routes are registered; the context lives as long as the server.
  ServiceContext* ctx = &ctx_;
  return [ctx, h = std::move(h)](const httplib::Request& req, httplib::Response& res) {
    h(req, res);
    const bool ok = res.status >= 200 && res.status < 300;
    if (ok && req.method != "GET" && req.method != "HEAD" && ctx->cache &&
        changes_cached_reads(req.path))
      ctx->cache->invalidate();
    compress_json_reply(req, res);
  };
}

httplib::Server::HandlerWithContentReader RouteTable::with_body(Handler h, size_t limit,
                                                                const char* limit_flag) {
  return [h = after(std::move(h)), limit, limit_flag](const httplib::Request& req,
                                                      httplib::Response& res,
                                                      const httplib::ContentReader& reader) {
    std::string body;
    bool too_large = false;
    // The receiver sees the bytes after any Content-Encoding was undone, so a small gzip body
    // that inflates past the limit stops here as well.
    const bool read = reader([&](const char* data, size_t n) {
      if (body.size() + n > limit) {
        too_large = true;
        return false;
      }
      body.append(data, n);
      return true;
    });
    if (too_large || !read) {
      close_after_reply(res);
      return reply_error(res, too_large ? 413 : 400,
                         too_large ? "request body exceeds the limit of " + std::to_string(limit) +
                                         " bytes (" + limit_flag + ")"
                                   : std::string("request body could not be read (cut off?)"));
    }
    // httplib owns the request object and hands the handler a const reference to it; the body is
    // the one member it leaves empty for content-reader routes, filled here once.
    const_cast<httplib::Request&>(req).body = std::move(body);
    h(req, res);
  };
}

RouteTable& RouteTable::Get(const std::string& pattern, Handler h) {
  svr_.Get(pattern, after(std::move(h)));
  return *this;
}

RouteTable& RouteTable::Post(const std::string& pattern, Handler h) {
  svr_.Post(pattern, with_body(std::move(h), ctx_.limits.max_body_bytes, "--max-body-bytes"));
  return *this;
}

RouteTable& RouteTable::Put(const std::string& pattern, Handler h) {
  svr_.Put(pattern, with_body(std::move(h), ctx_.limits.max_upload_bytes, "--max-upload-bytes"));
  return *this;
}

void RouteTable::refuse_unrouted_bodies() {
  auto refuse = [](const httplib::Request& req, httplib::Response& res,
                   const httplib::ContentReader&) {
    reply_error(res, 404, "no such endpoint: " + req.method + " " + req.path);
    close_after_reply(res);
  };
  svr_.Post(".*", refuse);
  svr_.Put(".*", refuse);
  svr_.Patch(".*", refuse);
  svr_.Delete(".*", refuse);
}

}  // namespace sj::server
