// RouteTable: what routes.cpp registers endpoints on. Every POST and PUT body is read through a
// counting receiver with its route's limit (JSON bodies --max-body-bytes, PUT uploads
// --max-upload-bytes) before the handler sees it, so chunked, length-less and compressed bodies
// are bounded too (413 naming the limit). After a handler, JSON replies get the cheap compression
// of compress_json_reply, and state changes that may alter the cached reads invalidate them.
#pragma once
#include <httplib.h>

#include <string>

#include "server/handlers/service_context.hpp"

namespace sj::server {

// Used only while routes are registered: the handlers it installs keep no pointer to it.
class RouteTable {
 public:
  using Handler = httplib::Server::Handler;
  RouteTable(httplib::Server& svr, ServiceContext& ctx) : svr_(svr), ctx_(ctx) {}

  RouteTable& Get(const std::string& pattern, Handler h);
  RouteTable& Post(const std::string& pattern, Handler h);  // JSON body
  RouteTable& Put(const std::string& pattern, Handler h);   // upload body

  // Bodies sent to no route are refused unread (404), never buffered.
  void refuse_unrouted_bodies();

 private:
  httplib::Server::HandlerWithContentReader with_body(Handler h, size_t limit,
                                                      const char* limit_flag);
  Handler after(Handler h);
  httplib::Server& svr_;
  ServiceContext& ctx_;
};

// Whether a successful state-changing call on `path` can change what /api/points or /api/fits
// answer (a finished job, a submission that adds a campaign to one, a cancel, a fit).
bool changes_cached_reads(const std::string& path);

}  // namespace sj::server
