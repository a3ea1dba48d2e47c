// Handlers of the analysis API: GET /api/points (JSON or POINTS.csv), GET/POST /api/fits, fit tasks and the model list.
#pragma once
#include <httplib.h>

#include "server/handlers/service_context.hpp"

namespace sj::server {

void get_points(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void get_fits(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void post_fits(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void get_fit_task(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void get_fit_models(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);

}  // namespace sj::server
