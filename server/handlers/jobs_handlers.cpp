// Job submission (validated with the local runner's parser, deduplicated by canonical key, one
// transaction per batch) and the read side of the job API.
#include "server/handlers/jobs_handlers.hpp"

#include <chrono>

#include "common/spec/job_cost.hpp"
#include "common/spec/job_spec.hpp"
#include "server/http_json.hpp"

namespace sj::server {
namespace {

using nlohmann::json;

constexpr int64_t kMaxPriority = 1'000'000'000;

double now_seconds() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

// Validates one spec against the parser and the server's limits; `prefix` names it in a batch.
Result<NewJob> to_new_job(const json& j, const std::string& prefix, const ServiceLimits& lim) {
  auto named = [&](const std::string& field, const std::string& msg) {
    return Error{field.empty() ? prefix.substr(0, prefix.size() ? prefix.size() - 1 : 0)
                               : prefix + field,
                 msg};
  };
  auto parsed = spec::parse_job_spec(j);
  if (!parsed) return named(parsed.error().field, parsed.error().message);
  const spec::JobSpec& s = parsed.value();
  if (s.N > lim.max_n)
    return named("N", "exceeds this server's limit of " + std::to_string(lim.max_n) +
                          " disks per job (--max-n)");
  if (s.strain_transient + s.strain_measure > lim.max_strain) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "strain_transient + strain_measure = %g exceeds this server's limit of %g "
                  "(--max-strain)",
                  s.strain_transient + s.strain_measure, lim.max_strain);
    return named("strain_measure", buf);
  }
  NewJob nj;
  nj.key = spec::canonical_key(s);
  nj.spec = spec::to_json(s);
  nj.spec.erase("campaign");
  nj.campaign = s.campaign;
  nj.phi = s.phi;
  nj.gamma_dot = s.gamma_dot;
  nj.mu = s.mu;
  nj.N = s.N;
  nj.method = spec::method_name(s.method);
  nj.seed = int64_t(s.seed);
  nj.engine_version = spec::engine_version();
  nj.cost = spec::estimated_particle_steps(s);
  return nj;
}

}  // namespace

json job_json(const JobRecord& r) {
  json spec = r.spec;
  if (!r.campaigns.empty()) spec["campaign"] = r.campaigns.front();
  json j = {{"id", r.id},           {"key", r.key},         {"spec", spec},
            {"campaigns", r.campaigns}, {"status", r.status}, {"attempts", r.attempts},
            {"progress", r.progress}, {"running", r.running}, {"result", r.summary},
            {"created", r.created}, {"updated", r.updated}};
  j["error"] = r.error ? json(*r.error) : json(nullptr);
  j["worker"] = r.worker ? json(*r.worker) : json(nullptr);
  j["finished"] = r.finished ? json(*r.finished) : json(nullptr);
  j["engine_version"] = r.engine_version;
  j["priority"] = r.priority;
  j["handbacks"] = r.handbacks;
  return j;
}

void post_jobs(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  if (req.body.size() > ctx.limits.max_body_bytes) {
    return reply_error(res, 413,
                       "request body of " + std::to_string(req.body.size()) +
                           " bytes exceeds the limit of " +
                           std::to_string(ctx.limits.max_body_bytes) + " (--max-body-bytes)");
  }
  auto body = parse_json_body(req);
  if (!body) return reply_error(res, 400, body.error());
  const json& j = body.value();
  std::vector<NewJob> jobs;
  int64_t priority = 0;
  if (j.is_object() && j.contains("jobs")) {
    const json& arr = j["jobs"];
    for (const auto& [k, v] : j.items()) {
      if (k != "jobs" && k != "priority")
        return reply_error(res, 400, "a batch has only the keys \"jobs\" and \"priority\"", k);
    }
    if (auto p = j.find("priority"); p != j.end()) {
      // Beside the batch, not in a spec: priority is not physics and not in the dedupe key.
      if (!p->is_number_integer() || p->get<int64_t>() < -kMaxPriority ||
          p->get<int64_t>() > kMaxPriority)
        return reply_error(res, 400,
                           "must be an integer in [-" + std::to_string(kMaxPriority) + ", " +
                               std::to_string(kMaxPriority) + "]",
                           "priority");
      priority = p->get<int64_t>();
    }
    if (!arr.is_array() || arr.empty())
      return reply_error(res, 400, "must be a non-empty array of job specs", "jobs");
    if (arr.size() > ctx.limits.max_batch) {
      return reply_error(res, 413,
                         "batch of " + std::to_string(arr.size()) + " jobs exceeds the limit of " +
                             std::to_string(ctx.limits.max_batch) + " (--max-batch)",
                         "jobs");
    }
    jobs.reserve(arr.size());
    for (size_t i = 0; i < arr.size(); ++i) {
      auto nj = to_new_job(arr[i], "jobs[" + std::to_string(i) + "].", ctx.limits);
      if (!nj) return reply_error(res, 400, nj.error());
      jobs.push_back(std::move(nj).value());
      jobs.back().priority = priority;
    }
  } else {
    auto nj = to_new_job(j, "", ctx.limits);
    if (!nj) return reply_error(res, 400, nj.error());
    jobs.push_back(std::move(nj).value());
  }
  auto outcomes = ctx.store.submit(jobs);
  json out = json::array();
  for (const auto& o : outcomes)
    out.push_back({{"id", o.id}, {"status", o.status}, {"duplicate", o.duplicate}});
  reply_json(res, 201, {{"jobs", out}});
}

void get_jobs(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  JobFilter f;
  f.status = query_string(req, "status");
  if (f.status && !is_status(*f.status)) {
    return reply_error(res, 400,
                       "must be one of queued, running, done, failed, cancelled (got \"" +
                           *f.status + "\")",
                       "status");
  }
  f.campaign = query_string(req, "campaign");
  auto limit = query_integer(req, "limit", 1, 10000);
  if (!limit) return reply_error(res, 400, limit.error());
  auto offset = query_integer(req, "offset", 0, INT64_MAX);
  if (!offset) return reply_error(res, 400, offset.error());
  auto since = query_number(req, "since");
  if (!since) return reply_error(res, 400, since.error());
  f.limit = limit.value().value_or(100);
  f.offset = offset.value().value_or(0);
  f.updated_since = since.value();
  // Read the clock before the query, so a poller passing it back as `since` misses no change.
  const double now = now_seconds();
  JobPage page = ctx.store.list(f);
  json jobs = json::array();
  for (const auto& r : page.jobs) jobs.push_back(job_json(r));
  reply_json(res, 200, {{"jobs", jobs}, {"total", page.total}, {"now", now}});
}

void get_job(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto id = path_id(req);
  auto job = id ? ctx.store.get(*id) : std::nullopt;
  if (!job) return reply_error(res, 404, "no job " + std::string(req.matches[1]), "id");
  json j = job_json(*job);
  j["checkpoint"] = ctx.blobs.has_checkpoint(*id);
  reply_json(res, 200, j);
}

void cancel_job(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto id = path_id(req);
  auto status = id ? ctx.store.cancel(*id) : std::nullopt;
  if (!status) return reply_error(res, 404, "no job " + std::string(req.matches[1]), "id");
  if (*status != "cancelled") {
    return reply_error(res, 409, "job " + std::to_string(*id) + " is already " + *status, "id");
  }
  reply_json(res, 200, {{"id", *id}, {"status", *status}});
}

void requeue_job(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto id = path_id(req);
  if (!id) return reply_error(res, 404, "no job " + std::string(req.matches[1]), "id");
  RequeueOutcome o = ctx.store.requeue(*id);
  if (!o.found) return reply_error(res, 404, "no job " + std::to_string(*id), "id");
  if (!o.requeued) {
    return reply_error(res, 409,
                       "job " + std::to_string(*id) + " is " + o.status +
                           ": only failed or cancelled jobs can be requeued",
                       "id");
  }
  reply_json(res, 200, {{"id", *id}, {"status", "queued"}});
}

void get_series(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto id = path_id(req);
  auto job = id ? ctx.store.get(*id) : std::nullopt;
  if (!job) return reply_error(res, 404, "no job " + std::string(req.matches[1]), "id");
  json rows = ctx.store.series(*id);
  reply_json(res, 200, {{"id", *id}, {"status", job->status}, {"series", rows}});
}

void get_result_h5(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto id = path_id(req);
  auto job = id ? ctx.store.get(*id) : std::nullopt;
  if (!job) return reply_error(res, 404, "no job " + std::string(req.matches[1]), "id");
  if (job->status != "done")
    return reply_error(res, 404, "job " + std::to_string(*id) + " is " + job->status +
                                     ": no result yet", "id");
  auto bytes = ctx.blobs.read_result(*id);
  if (!bytes) return reply_error(res, 500, "result file of job " + std::to_string(*id) + " is missing");
  res.status = 200;
  res.set_header("Content-Disposition",
                 "attachment; filename=\"job-" + std::to_string(*id) + ".h5\"");
  res.set_content(std::move(*bytes), "application/x-hdf5");
}

}  // namespace sj::server
