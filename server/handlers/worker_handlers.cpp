// The lease protocol over HTTP. A stale holder (its lease expired and the job went to another
// worker) gets 409 and must drop the job; a cancelled job answers "stop" at the next heartbeat.
#include "server/handlers/worker_handlers.hpp"

#include <algorithm>
#include <iterator>

#include "common/util/sha256.hpp"
#include "server/fit_service.hpp"
#include "server/http_json.hpp"

namespace sj::server {
namespace {

using nlohmann::json;

// Replies for a lease that is not (or no longer) usable; returns true when it replied.
bool reject_lease(LeaseState s, int64_t id, httplib::Response& res) {
  switch (s) {
    case LeaseState::kOk:
      return false;
    case LeaseState::kNotFound:
      reply_error(res, 404, "no job " + std::to_string(id), "id");
      return true;
    case LeaseState::kCancelled:
      reply_json(res, 409, {{"error", "job " + std::to_string(id) + " was cancelled"},
                            {"field", ""}, {"action", "stop"}, {"reason", "cancelled"}});
      return true;
    case LeaseState::kDone:
      reply_json(res, 409, {{"error", "job " + std::to_string(id) + " is already done"},
                            {"field", "X-Lease"}, {"action", "stop"}, {"reason", "done"}});
      return true;
    case LeaseState::kLost:
      reply_json(res, 409, {{"error", "lease on job " + std::to_string(id) +
                                          " is not held by this worker (expired or finished)"},
                            {"field", "X-Lease"}, {"action", "stop"}, {"reason", "lost"}});
      return true;
  }
  return false;
}

struct LeaseRef {
  int64_t id = 0;
  std::string token;
};

// The {id} and X-Lease of a worker call, or a 400/404 reply.
std::optional<LeaseRef> lease_ref(const httplib::Request& req, httplib::Response& res) {
  auto id = path_id(req);
  if (!id) {
    reply_error(res, 404, "no job " + std::string(req.matches[1]), "id");
    return std::nullopt;
  }
  std::string token = req.get_header_value("X-Lease");
  if (token.empty()) {
    reply_error(res, 400, "missing the lease token of the claim", "X-Lease");
    return std::nullopt;
  }
  return LeaseRef{*id, token};
}

bool check_upload_size(const ServiceContext& ctx, const httplib::Request& req,
                       httplib::Response& res) {
  if (req.body.size() <= ctx.limits.max_upload_bytes) return true;
  reply_error(res, 413, "upload of " + std::to_string(req.body.size()) +
                            " bytes exceeds the limit of " +
                            std::to_string(ctx.limits.max_upload_bytes) + " (--max-upload-bytes)");
  return false;
}

std::optional<json> json_body(const httplib::Request& req, httplib::Response& res) {
  auto body = parse_json_body(req);
  if (!body) {
    reply_error(res, 400, body.error());
    return std::nullopt;
  }
  if (!body.value().is_object()) {
    reply_error(res, 400, "request body must be a JSON object");
    return std::nullopt;
  }
  return body.value();
}

}  // namespace

void worker_claim(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto body = json_body(req, res);
  if (!body) return;
  auto w = body->find("worker");
  const std::string worker = w != body->end() && w->is_string() ? w->get<std::string>() : "";
  if (worker.empty() || worker.size() > 200)
    return reply_error(res, 400, "must name the worker (1 to 200 characters)", "worker");
  ClaimFilter filter;
  if (auto v = body->find("engine_version"); v != body->end()) {
    if (!v->is_string() || v->get<std::string>().empty() || v->get<std::string>().size() > 100)
      return reply_error(res, 400, "must be the worker's engine version (a non-empty string)",
                         "engine_version");
    filter.engine_version = v->get<std::string>();
  }
  if (auto m = body->find("max_particle_steps"); m != body->end()) {
    if (!m->is_number() || !(m->get<double>() >= 0))
      return reply_error(res, 400, "must be a number >= 0 (particle-steps this worker can run)",
                         "max_particle_steps");
    filter.max_particle_steps = m->get<double>();
  }
  auto lease = ctx.store.claim(worker, filter);
  if (!lease) {
    res.status = 204;  // queue empty
    return;
  }
  const bool has_checkpoint = ctx.blobs.has_checkpoint(lease->job_id);
  reply_json(res, 200,
             {{"id", lease->job_id},
              {"lease", lease->token},
              {"attempt", lease->attempt},
              {"spec", lease->spec},
              {"lease_seconds", ctx.lease_seconds},
              // Four beats per lease: one lost request does not cost the job.
              {"heartbeat_seconds", ctx.lease_seconds / 4},
              {"checkpoint", has_checkpoint},
              {"estimated_particle_steps", lease->estimated_particle_steps
                                               ? json(*lease->estimated_particle_steps)
                                               : json(nullptr)}});
}

void worker_heartbeat(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto ref = lease_ref(req, res);
  if (!ref) return;
  auto body = json_body(req, res);
  if (!body) return;
  Heartbeat hb;
  if (auto p = body->find("progress"); p != body->end()) {
    if (!p->is_number()) return reply_error(res, 400, "must be a number", "progress");
    hb.progress = p->get<double>();
  }
  if (!(hb.progress >= 0 && hb.progress <= 1))
    return reply_error(res, 400, "must be in [0, 1]", "progress");
  hb.running = body->value("running", json(nullptr));
  if (auto it = body->find("series"); it != body->end()) {
    if (!it->is_array()) return reply_error(res, 400, "must be an array", "series");
    for (const auto& r : *it) {
      if (!r.is_object() || !r.contains("index") || !r["index"].is_number_unsigned() ||
          !r.contains("row") || !r["row"].is_object())
        return reply_error(res, 400, "rows must be {\"index\": n >= 0, \"row\": {...}}", "series");
      hb.series.emplace_back(r["index"].get<int64_t>(), r["row"]);
    }
  }
  LeaseState s = ctx.store.heartbeat(ref->id, ref->token, hb);
  if (reject_lease(s, ref->id, res)) return;
  reply_json(res, 200, {{"action", "continue"}});
}

void worker_put_checkpoint(ServiceContext& ctx, const httplib::Request& req,
                           httplib::Response& res) {
  auto ref = lease_ref(req, res);
  if (!ref || !check_upload_size(ctx, req, res)) return;
  if (reject_lease(ctx.store.check_lease(ref->id, ref->token), ref->id, res)) return;
  ctx.blobs.put_checkpoint(ref->id, req.body);
  res.status = 204;
}

void worker_get_checkpoint(ServiceContext& ctx, const httplib::Request& req,
                           httplib::Response& res) {
  auto ref = lease_ref(req, res);
  if (!ref) return;
  if (reject_lease(ctx.store.check_lease(ref->id, ref->token), ref->id, res)) return;
  auto bytes = ctx.blobs.read_checkpoint(ref->id);
  if (!bytes) return reply_error(res, 404, "job " + std::to_string(ref->id) + " has no checkpoint");
  res.status = 200;
  res.set_content(std::move(*bytes), "application/x-hdf5");
}

void worker_put_result(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto ref = lease_ref(req, res);
  if (!ref || !check_upload_size(ctx, req, res)) return;
  LeaseState s = ctx.store.check_lease(ref->id, ref->token);
  // Already completed under this lease (a retry after a lost reply): the stored file stands.
  if (s == LeaseState::kDone) {
    res.status = 204;
    return;
  }
  if (reject_lease(s, ref->id, res)) return;
  ctx.blobs.stage_result(ref->id, ref->token, req.body);
  // The digest lets a retried complete recognise this upload once it has been moved into place.
  if (reject_lease(ctx.store.record_upload(ref->id, ref->token, sha256_hex(req.body)), ref->id,
                   res))
    return;
  res.status = 204;
}

void worker_complete(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto ref = lease_ref(req, res);
  if (!ref) return;
  auto body = json_body(req, res);
  if (!body) return;
  auto summary = body->find("summary");
  if (summary == body->end() || !summary->is_object())
    return reply_error(res, 400, "must be the result summary object", "summary");
  std::vector<json> series;
  if (auto it = body->find("series"); it != body->end()) {
    if (!it->is_array()) return reply_error(res, 400, "must be an array of rows", "series");
    series.assign(it->begin(), it->end());
  }
  const json done = {{"id", ref->id}, {"status", "done"}};
  LeaseState s = ctx.store.check_lease(ref->id, ref->token);
  // Done under this very lease: an earlier try committed and its reply was lost.
  if (s == LeaseState::kDone) return reply_json(res, 200, done);
  if (reject_lease(s, ref->id, res)) return;
  // File first, then the row: a crash in between leaves a result nobody points to, never a
  // done job without its file. A retry after a failed commit finds no staged file but this
  // lease's upload already in place (recognised by its digest) and commits the row.
  if (ctx.blobs.has_staged_result(ref->id, ref->token)) {
    ctx.blobs.commit_result(ref->id, ref->token);
  } else {
    auto digest = ctx.store.upload_digest(ref->id, ref->token);
    auto in_place = digest ? ctx.blobs.read_result(ref->id) : std::nullopt;
    if (!in_place || sha256_hex(*in_place) != *digest)
      return reply_error(res, 409, "upload result.h5 (PUT .../result) before complete", "result");
  }
  s = ctx.store.complete(ref->id, ref->token, *summary, series);
  if (s == LeaseState::kDone) return reply_json(res, 200, done);
  if (reject_lease(s, ref->id, res)) return;
  ctx.blobs.drop_checkpoint(ref->id);
  if (ctx.fits) {
    if (auto job = ctx.store.get(ref->id)) ctx.fits->notify(job->campaigns);
  }
  reply_json(res, 200, done);
}

void worker_fail(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto ref = lease_ref(req, res);
  if (!ref) return;
  auto body = json_body(req, res);
  if (!body) return;
  auto err = body->find("error");
  if (err == body->end() || !err->is_string() || err->get<std::string>().empty())
    return reply_error(res, 400, "must say what went wrong", "error");
  auto retry_it = body->find("retry");
  if (retry_it != body->end() && !retry_it->is_boolean())
    return reply_error(res, 400, "must be true or false", "retry");
  const bool retry = retry_it != body->end() && retry_it->get<bool>();
  LeaseState s = ctx.store.fail(ref->id, ref->token, err->get<std::string>(), retry);
  if (reject_lease(s, ref->id, res)) return;
  auto job = ctx.store.get(ref->id);
  reply_json(res, 200, {{"id", ref->id}, {"status", job ? job->status : "failed"}});
}

// An infrastructure hand-back (the worker was signalled, reached its time limit or shuts down):
// the job is queued again at once and the attempt is not spent.
void worker_release(ServiceContext& ctx, const httplib::Request& req, httplib::Response& res) {
  auto ref = lease_ref(req, res);
  if (!ref) return;
  auto body = json_body(req, res);
  if (!body) return;
  auto reason = body->find("reason");
  static const std::string kReasons[] = {"signal", "time_limit", "shutdown"};
  if (reason == body->end() || !reason->is_string() ||
      std::find(std::begin(kReasons), std::end(kReasons), reason->get<std::string>()) ==
          std::end(kReasons))
    return reply_error(res, 400, "must be \"signal\", \"time_limit\" or \"shutdown\"", "reason");
  bool checkpointed = false;
  if (auto c = body->find("checkpointed"); c != body->end()) {
    if (!c->is_boolean()) return reply_error(res, 400, "must be true or false", "checkpointed");
    checkpointed = c->get<bool>();
  }
  LeaseState s = ctx.store.release(ref->id, ref->token, reason->get<std::string>(), checkpointed);
  if (reject_lease(s, ref->id, res)) return;
  reply_json(res, 200, {{"id", ref->id}, {"status", "queued"}});
}

}  // namespace sj::server
