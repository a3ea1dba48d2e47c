// Points aggregated over seeds (server/points.hpp) and fits (server/fit_service.hpp) over HTTP.
#include "server/handlers/analysis_handlers.hpp"

#include "server/fit_service.hpp"
#include "server/http_json.hpp"
#include "server/points.hpp"

namespace sj::server {

using nlohmann::json;

void get_points(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  PointFilter f;
  f.method = query_string(req, "method");
  if (f.method && *f.method != "sllod" && *f.method != "qs")
    return reply_error(res, 400, "must be sllod or qs (got \"" + *f.method + "\")", "method");
  auto mu = query_number(req, "mu");
  if (!mu) return reply_error(res, 400, mu.error());
  f.mu = mu.value();
  const auto format = query_string(req, "format").value_or("json");
  if (format != "json" && format != "csv")
    return reply_error(res, 400, "must be json or csv (got \"" + format + "\")", "format");
  auto rows = aggregate_points(ctx.store.done_jobs(query_string(req, "campaign")), f);
  if (format == "csv") {
    res.status = 200;
    res.set_content(to_csv(rows), "text/csv");
    return;
  }
  json out = json::array();
  for (const auto& r : rows) out.push_back(to_json(r));
  reply_json(res, 200, {{"points", out}});
}

void get_fits(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  const std::string campaign = query_string(req, "campaign").value_or("");
  json out = json::array();
  for (const auto& f : ctx.store.latest_fits(campaign)) out.push_back(fit_record_json(f));
  reply_json(res, 200, {{"campaign", campaign}, {"fits", out}});
}

void post_fits(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (!ctx.fits) return reply_error(res, 503, "fits are not enabled on this server");
  if (req.body.size() > ctx.limits.max_body_bytes)
    return reply_error(res, 413, "request body exceeds the limit (--max-body-bytes)");
  auto body = parse_json_body(req);
  if (!body) return reply_error(res, 400, body.error());
  auto rec = ctx.fits->fit_now(body.value());
  if (!rec) return reply_error(res, 400, rec.error());
  reply_json(res, 200, fit_record_json(rec.value()));
}

}  // namespace sj::server
