// Handlers of the public job API (spec/interfaces.md "REST API"): submit, list, get, cancel,
// requeue, series, result.h5.
#pragma once
#include <httplib.h>

#include <nlohmann/json.hpp>

#include "server/handlers/service_context.hpp"

namespace sj::server {

void post_jobs(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void get_jobs(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void get_job(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void cancel_job(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void requeue_job(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void get_series(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);
void get_result_h5(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res);

nlohmann::json job_json(const JobRecord& job);

}  // namespace sj::server
