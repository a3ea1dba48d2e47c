// The URL table of shearjam-server (spec/interfaces.md "REST API", docs/service.md).
#pragma once
#include "server/handlers/service_context.hpp"
#include "server/route_table.hpp"

namespace sj::server {
void register_routes(RouteTable& svr, ServiceContext& ctx);
}  // namespace sj::server
