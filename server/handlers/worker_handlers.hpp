// Handlers of the worker protocol (docs/service.md "Worker protocol"): claim with a lease,
// heartbeat with progress and series rows, checkpoint upload/download, result upload,
// complete (idempotent), fail, release (a hand-back that spends no attempt). Every call after
// claim carries the lease token in the X-Lease header.
#pragma once
#include <httplib.h>

#include "server/handlers/service_context.hpp"

namespace sj::server {

void worker_claim(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void worker_heartbeat(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void worker_put_checkpoint(ServiceContext& ctx, const httplib::Request& req,
                           httplib::Response& res);
void worker_get_checkpoint(ServiceContext& ctx, const httplib::Request& req,
                           httplib::Response& res);
void worker_put_result(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void worker_complete(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void worker_fail(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void worker_release(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);

}  // namespace sj::server
