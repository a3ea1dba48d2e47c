// The URL table of shearjam-server (spec/interfaces.md "REST API", docs/service.md).
#pragma once
#include <httplib.h>

#include "server/handlers/service_context.hpp"

namespace sj::server {
void register_routes(httplib::Server& svr, ServiceContext& ctx);
}  // namespace sj::server
