// Points aggregated over seeds (server/points.hpp) and fits (server/fit_service.hpp) over HTTP.
#include "server/handlers/analysis_handlers.hpp"

#include "common/fit/registry.hpp"
#include "common/spec/fit_json.hpp"
#include "server/fit_request.hpp"
#include "server/fit_service.hpp"
#include "server/http_json.hpp"
#include "server/points.hpp"
#include "server/read_cache.hpp"

namespace sj::server {

using nlohmann::json;

namespace {

// The request's path and parameters in a fixed order: one cache entry per distinct query.
std::string cache_key(const httplib::Request& req) {
  std::string key = req.path;
  for (const auto& [k, v] : req.params) key += "\n" + k + "=" + v;  // multimap: sorted by name
  return key;
}

// Replies from the read cache, or runs `make` (which fills `res`) and files a 200 under the
// version read before it queried (server/read_cache.hpp).
template <typename Make>
void cached(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res, Make make) {
  if (!ctx.cache) return make();
  const std::string key = cache_key(req);
  if (auto hit = ctx.cache->get(key)) {
    res.status = 200;
    res.set_content(std::move(hit->body), hit->content_type);
    return;
  }
  const uint64_t version = ctx.cache->version();
  make();
  if (res.status == 200)
    ctx.cache->put(key, version, {res.get_header_value("Content-Type"), res.body});
}

}  // namespace

void get_points(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  PointFilter f;
  f.method = query_string(req, "method");
  if (f.method && *f.method != "sllod" && *f.method != "qs")
    return reply_error(res, 400, "must be sllod or qs (got \"" + *f.method + "\")", "method");
  auto mu = query_number(req, "mu");
  if (!mu) return reply_error(res, 400, mu.error());
  f.mu = mu.value();
  f.protocol = query_string(req, "protocol");
  const auto per = query_string(req, "per").value_or("point");
  if (per != "point" && per != "seed")
    return reply_error(res, 400, "must be point or seed (got \"" + per + "\")", "per");
  const auto format = query_string(req, "format").value_or("json");
  if (format != "json" && format != "csv")
    return reply_error(res, 400, "must be json or csv (got \"" + format + "\")", "format");
  cached(ctx, req, res, [&] {
    auto rows = aggregate_points(ctx.store.done_jobs(query_string(req, "campaign")), f);
    if (format == "csv") {
      res.status = 200;
      res.set_content(per == "seed" ? to_seed_csv(rows) : to_csv(rows), "text/csv");
      return;
    }
    json out = json::array();
    for (const auto& r : rows) out.push_back(to_json(r));
    reply_json(res, 200, {{"points", out}});
  });
}

void get_fits(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (!ctx.fits) return reply_error(res, 503, "fits are not enabled on this server");
  cached(ctx, req, res, [&] {
    reply_json(res, 200, ctx.fits->fits_json(query_string(req, "campaign").value_or("")));
  });
}

// Without a bootstrap the fit runs on the HTTP thread (a Ceres fit of a campaign takes
// milliseconds); with one it becomes a task: 202 and an id to poll at /api/fit-tasks/ID.
void post_fits(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (!ctx.fits) return reply_error(res, 503, "fits are not enabled on this server");
  auto body = parse_json_body(req);
  if (!body) return reply_error(res, 400, body.error());
  auto fit_req = parse_fit_request(body.value());
  if (!fit_req) return reply_error(res, 400, fit_req.error());
  if (fit_req.value().bootstrap > 0) {
    const int64_t id = ctx.fits->submit_task(fit_req.value());
    const std::string poll = "/api/fit-tasks/" + std::to_string(id);
    res.set_header("Location", poll);
    return reply_json(res, 202, {{"task", id}, {"status", "queued"}, {"poll", poll}});
  }
  auto rec = ctx.fits->fit_now(fit_req.value(), "user");
  if (!rec) return reply_error(res, 400, rec.error());
  reply_json(res, 200, fit_record_json(rec.value()));
}

void get_fit_task(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (!ctx.fits) return reply_error(res, 503, "fits are not enabled on this server");
  const std::string text = req.matches[1];
  const int64_t id = text.size() > 18 ? -1 : std::stoll(text);
  json t = ctx.fits->task_json(id);
  if (t.is_null())
    return reply_error(
        res, 404,
        "no fit task " + std::to_string(id) + " (tasks live in memory until the server restarts)");
  reply_json(res, 200, t);
}

void get_fit_models(ServiceContext&, const httplib::Request&, httplib::Response& res) {
  json models = spec::models_json();
  // Whether a request may ask for corrections to scaling (the dashboard's switch).
  for (auto& m : models) {
    const fit::ModelInfo* info = fit::find_model(m["name"].get<std::string>());
    m["corrections"] = info && info->corrections;
  }
  reply_json(res, 200, {{"models", models}});
}

}  // namespace sj::server
