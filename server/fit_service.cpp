// Fit requests -> the campaign's points of the model and one protocol -> sj::fit::fit -> stored
// FitRecord (request, origin, jobs, fingerprint). Automatic refits are debounced with a maximum
// wait; bootstrap fits run as tasks on their own thread.
#include "server/fit_service.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "common/fit/fit.hpp"
#include "common/fit/registry.hpp"
#include "common/spec/fit_json.hpp"
#include "server/points.hpp"

namespace sj::server {
namespace {

using nlohmann::json;

constexpr size_t kKeptTasks = 1000;  // finished tasks remembered for polling (in memory)
constexpr int64_t kUserFitsShown = 50;

double now_seconds() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

Result<fit::FitOptions> to_fit_options(const FitRequest& r) {
  fit::FitOptions opt;
  opt.model = r.model;  // parse_fit_request checked it against the registry
  if (r.scaling_case) opt.scaling_case = r.scaling_case;
  opt.phi_range = r.phi_range;
  opt.gamma_dot_range = r.gamma_dot_range;
  opt.bootstrap = r.bootstrap;
  opt.phi_J = r.phi_J;
  opt.corrections = r.corrections;
  opt.correction_omega = r.omega;
  return opt;
}

// Case A's phi_J when the request names none: the newest jammed_fraction fit of the campaign
// (automatic refits: the newest automatic one). Never an older fit behind a failed one: if the
// newest did not converge, case A cannot run and says so.
struct PhiJSource {
  double value = 0, err = 0;
  json from;
};

Result<PhiJSource> phi_J_from_fits(JobStore& store, const std::string& campaign,
                                   const std::string& origin) {
  const auto latest = store.latest_fits(
      campaign, origin == "auto" ? std::optional<std::string>("auto") : std::nullopt);
  for (const auto& f : latest) {
    if (f.kind != "jammed_fraction") continue;
    const json from = {{"fit", f.id}, {"origin", f.origin}, {"computed", f.computed}};
    const json& p = f.result.value("params", json::object());
    if (f.status != "ok" || !p.contains("phi_J") || !p["phi_J"]["value"].is_number()) {
      return Error{"phi_J", "the newest " + std::string(origin == "auto" ? "automatic " : "") +
                                "jammed_fraction fit of campaign '" + campaign + "' (id " +
                                std::to_string(f.id) + ") did not converge (" +
                                f.result.value("message", std::string()) +
                                "): pass phi_J, or refit jammed_fraction"};
    }
    PhiJSource s;
    s.value = p["phi_J"]["value"].get<double>();
    // stderr is null when the covariance could not be computed
    s.err = p["phi_J"]["stderr"].is_number() ? p["phi_J"]["stderr"].get<double>() : 0.0;
    s.from = from;
    return s;
  }
  return Error{"phi_J", "case A needs phi_J: pass it, or fit jammed_fraction for campaign '" +
                            campaign + "' first"};
}

json failed_result(const FitRequest& r, const std::string& message) {
  return {{"model", r.model},
          {"case", r.scaling_case ? json(std::string(1, r.scaling_case)) : json(nullptr)},
          {"params", json::object()},
          {"converged", false},
          {"failed", true},
          {"message", message}};
}

// The request as stored minus what the server added, so it parses again (stale checks).
json request_as_given(const json& stored) {
  json r = stored;
  for (const char* k : {"phi_J_used", "phi_J_from", "auto"}) r.erase(k);
  return r;
}

}  // namespace

json fit_record_json(const FitRecord& r, std::optional<bool> stale) {
  json j = {{"id", r.id},
            {"campaign", r.campaign},
            {"kind", r.kind},
            {"origin", r.origin},
            {"status", r.status},
            {"failed", r.status != "ok"},
            {"computed", r.computed},
            {"request", r.request},
            {"result", r.result},
            {"points", r.points},
            {"jobs", r.jobs},
            {"fingerprint", r.fingerprint},
            {"protocol", r.protocol}};
  j["protocol_fields"] = r.result.value("protocol_fields", json(nullptr));
  j["stale"] = stale ? json(*stale) : json(nullptr);
  return j;
}

FitService::FitService(JobStore& store, FitServiceOptions options) : store_(store), opt_(options) {}

FitService::~FitService() { stop(); }

void FitService::start() {
  refit_thread_ = std::thread([this] { refit_loop(); });
  task_thread_ = std::thread([this] { task_loop(); });
}

void FitService::stop() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  task_cv_.notify_all();
  if (refit_thread_.joinable()) refit_thread_.join();
  if (task_thread_.joinable()) task_thread_.join();
}

void FitService::notify(const std::vector<std::string>& campaigns) {
  {
    std::lock_guard lock(mu_);
    const double t = now_seconds();
    if (dirty_.empty()) first_notify_ = t;
    if (campaigns.empty()) dirty_.insert("");
    dirty_.insert(campaigns.begin(), campaigns.end());
    last_notify_ = t;
  }
  cv_.notify_all();
}

int64_t FitService::rounds() const {
  std::lock_guard lock(mu_);
  return rounds_;
}

void FitService::refit_loop() {
  std::unique_lock lock(mu_);
  while (!stop_) {
    if (dirty_.empty()) {
      cv_.wait(lock);
      continue;
    }
    // Wait for a quiet spell, but never longer than max_wait after the first new point: a steady
    // stream of completions must not postpone every refit.
    const double t = now_seconds();
    const double until_quiet = opt_.debounce_seconds - (t - last_notify_);
    const double until_deadline = opt_.max_wait_seconds - (t - first_notify_);
    const double wait = std::min(until_quiet, until_deadline);
    if (wait > 0) {
      cv_.wait_for(lock, std::chrono::duration<double>(wait));
      continue;
    }
    std::set<std::string> todo;
    todo.swap(dirty_);
    lock.unlock();
    for (const auto& c : todo) {
      try {
        refit_campaign(c);
      } catch (const std::exception& e) {
        // A background refit has no caller to tell: log it, keep the service up.
        spdlog::warn("refit of campaign '{}' failed: {}", c, e.what());
      }
    }
    lock.lock();
    ++rounds_;
  }
}

int64_t FitService::save(const FitRecord& rec) {
  const int64_t id = store_.save_fit(rec);
  if (opt_.on_fit_saved) opt_.on_fit_saved();
  return id;
}

std::vector<PointRow> FitService::campaign_points(const std::string& campaign) {
  return aggregate_points(
      store_.done_jobs(campaign.empty() ? std::nullopt : std::optional(campaign)), PointFilter{});
}

void FitService::refit_campaign(const std::string& campaign) {
  const auto points = campaign_points(campaign);
  auto has = [&](const std::string& model) {
    for (const auto& p : points)
      if (model_accepts(model, p)) return true;
    return false;
  };
  // Registry order, which puts jammed_fraction first: scaling case A takes its phi_J from it.
  for (const auto& m : fit::models()) {
    if (!has(m.name)) continue;
    std::vector<std::string> cases = m.cases.empty() ? std::vector<std::string>{""} : m.cases;
    for (const auto& c : cases) {
      json body = {{"model", m.name}, {"campaign", campaign}};
      if (!c.empty()) body["case"] = c;
      if (opt_.auto_bootstrap > 0) body["bootstrap"] = opt_.auto_bootstrap;
      auto req = parse_fit_request(body);
      if (!req) continue;  // our own request: cannot happen
      auto rec = fit_now(req.value(), "auto");
      if (!rec)
        spdlog::warn("automatic {} fit of '{}': {}", req.value().kind(), campaign,
                     rec.error().to_string());
    }
  }
}

Result<FitRecord> FitService::fit_now(const FitRequest& req, const std::string& origin) {
  auto opt = to_fit_options(req);
  if (!opt) return opt.error();
  auto sel = select_points(campaign_points(req.campaign), req, std::nullopt);
  if (!sel) return sel.error();

  FitRecord rec;
  rec.campaign = req.campaign;
  rec.kind = req.kind();
  rec.origin = origin;
  rec.request = req.raw;
  rec.jobs = sel.value().jobs;
  rec.fingerprint = sel.value().fingerprint;
  rec.protocol = sel.value().protocol;
  rec.points = json::array();
  for (const auto& r : sel.value().rows) rec.points.push_back(to_json(r));
  rec.computed = now_seconds();
  auto store_failed = [&](const Error& e) -> Result<FitRecord> {
    // A user sees the error in the reply; an automatic fit has nobody to tell, so its failure
    // is stored and shown in place of the previous result.
    if (origin != "auto") return e;
    rec.status = "failed";
    rec.result = failed_result(req, e.to_string());
    rec.id = save(rec);
    return rec;
  };

  if (req.model == "scaling" && req.scaling_case == 'A' && !req.phi_J) {
    auto pj = phi_J_from_fits(store_, req.campaign, origin);
    if (!pj) return store_failed(pj.error());
    opt.value().phi_J = pj.value().value;
    opt.value().phi_J_err = pj.value().err;
    rec.request["phi_J_from"] = pj.value().from;
  }
  if (opt.value().phi_J) rec.request["phi_J_used"] = *opt.value().phi_J;
  if (sel.value().rows.empty())
    return store_failed(
        Error{"campaign", "no " + req.model + " points in campaign '" + req.campaign + "'"});

  std::vector<fit::Point> points;
  for (const auto& r : sel.value().rows) points.push_back(to_fit_point(r));
  auto result = fit::fit(points, opt.value());
  if (!result) {
    Error e = result.error();
    if (e.field == "correction_omega") e.field = "omega";  // the request's name for it
    return store_failed(e);
  }
  rec.result = spec::to_json(result.value());
  rec.status = result.value().converged ? "ok" : "failed";
  rec.result["protocol"] = sel.value().protocol;
  rec.result["protocol_fields"] = sel.value().protocol_fields;
  rec.result["other_protocols"] = sel.value().other_protocols;
  rec.id = save(rec);
  return rec;
}

int64_t FitService::submit_task(const FitRequest& request) {
  int64_t id;
  {
    std::lock_guard lock(mu_);
    id = next_task_++;
    Task t;
    t.request = request;
    t.created = now_seconds();
    tasks_.emplace(id, std::move(t));
    task_queue_.push_back(id);
    // Forget the oldest finished tasks; their fits stay in the store.
    for (auto it = tasks_.begin(); tasks_.size() > kKeptTasks && it != tasks_.end();) {
      if (it->second.status == "done" || it->second.status == "failed")
        it = tasks_.erase(it);
      else
        ++it;
    }
  }
  task_cv_.notify_all();
  return id;
}

json FitService::task_json(int64_t id) const {
  std::optional<Task> t;
  {
    std::lock_guard lock(mu_);
    auto it = tasks_.find(id);
    if (it == tasks_.end()) return nullptr;
    t = it->second;
  }
  json j = {{"id", id},
            {"status", t->status},
            {"request", t->request.raw},
            {"created", t->created},
            {"started", t->started},
            {"finished", t->finished}};
  if (t->error) j["error"] = {{"field", t->error->field}, {"message", t->error->message}};
  if (t->fit_id) {
    j["fit_id"] = *t->fit_id;
    if (auto rec = store_.get_fit(*t->fit_id)) j["fit"] = fit_record_json(*rec);
  }
  return j;
}

void FitService::task_loop() {
  std::unique_lock lock(mu_);
  while (!stop_) {
    if (task_queue_.empty()) {
      task_cv_.wait(lock);
      continue;
    }
    const int64_t id = task_queue_.front();
    task_queue_.pop_front();
    Task& t = tasks_.at(id);  // queued tasks are never erased
    t.status = "running";
    t.started = now_seconds();
    const FitRequest req = t.request;
    lock.unlock();
    Result<FitRecord> rec = Error{"", "not run"};
    try {
      rec = fit_now(req, "user");
    } catch (const std::exception& e) {
      rec = Error{"", e.what()};
    }
    lock.lock();
    Task& done = tasks_.at(id);
    done.finished = now_seconds();
    if (rec) {
      done.status = "done";
      done.fit_id = rec.value().id;
    } else {
      done.status = "failed";
      done.error = rec.error();
    }
  }
}

json FitService::fits_json(const std::string& campaign) {
  const auto points = campaign_points(campaign);
  auto with_stale = [&](const FitRecord& r) {
    std::optional<bool> stale;
    auto req = parse_fit_request(request_as_given(r.request));
    if (req && !r.fingerprint.empty()) {
      auto sel = select_points(points, req.value(),
                               r.protocol.empty() ? std::nullopt : std::optional(r.protocol));
      if (sel) stale = sel.value().fingerprint != r.fingerprint;
    }
    return fit_record_json(r, stale);
  };
  json latest = json::array(), automatic = json::array(), user = json::array();
  for (const auto& f : store_.latest_fits(campaign, std::nullopt)) latest.push_back(with_stale(f));
  for (const auto& f : store_.latest_fits(campaign, "auto")) automatic.push_back(with_stale(f));
  for (const auto& f : store_.fits(campaign, "user", kUserFitsShown)) user.push_back(with_stale(f));
  return {{"campaign", campaign}, {"fits", latest}, {"auto", automatic}, {"user", user}};
}

}  // namespace sj::server
