// Fit requests -> points of the campaign (the model decides which: QS for jammed_fraction, SL
// frictionless for scaling, SL frictional for frictional) -> sj::fit::fit -> stored FitRecord.
#include "server/fit_service.hpp"

#include <chrono>
#include <cstdio>

#include "common/fit/fit.hpp"
#include "common/fit/registry.hpp"
#include "common/spec/fit_json.hpp"
#include "server/points.hpp"

namespace sj::server {
namespace {

using nlohmann::json;

double now_seconds() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

Result<std::optional<std::pair<double, double>>> read_range(const json& req, const char* key) {
  auto it = req.find(key);
  if (it == req.end() || it->is_null()) return std::optional<std::pair<double, double>>{};
  if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number())
    return Error{key, "must be [lo, hi] with two numbers"};
  double lo = (*it)[0].get<double>(), hi = (*it)[1].get<double>();
  if (!(lo < hi)) return Error{key, "must have lo < hi"};
  return std::optional<std::pair<double, double>>{std::pair{lo, hi}};
}

// Which points a model is fitted to: the registry's filter (method, and mu zero/positive/any).
PointFilter filter_for(const fit::ModelInfo& m) {
  PointFilter f;
  f.method = m.filter.method;
  if (m.filter.mu == fit::MuFilter::kZero) f.mu = 0.0;
  return f;
}

std::vector<PointRow> model_points(JobStore& store, const std::string& campaign,
                                   const std::string& model) {
  const fit::ModelInfo& m = *fit::find_model(model);
  auto rows = aggregate_points(
      store.done_jobs(campaign.empty() ? std::nullopt : std::optional(campaign)), filter_for(m));
  std::erase_if(rows, [&m](const PointRow& p) { return !m.filter.accepts(p.method, p.mu); });
  return rows;
}

// Case A's phi_J: the latest jammed_fraction fit of the campaign, if it converged (an unconverged
// fit's phi_J may sit anywhere, e.g. at a bound, and must not feed case A).
std::optional<std::pair<double, double>> latest_phi_J(JobStore& store, const std::string& c) {
  for (const auto& f : store.latest_fits(c)) {
    if (f.kind != "jammed_fraction") continue;
    if (!f.result.value("converged", false)) continue;
    const json& p = f.result["params"];
    if (p.contains("phi_J") && p["phi_J"]["value"].is_number()) {
      // stderr is null when the covariance could not be computed
      const double e = p["phi_J"]["stderr"].is_number() ? p["phi_J"]["stderr"].get<double>() : 0.0;
      return std::pair{p["phi_J"]["value"].get<double>(), e};
    }
  }
  return std::nullopt;
}

}  // namespace

json fit_record_json(const FitRecord& r) {
  return {{"id", r.id},         {"campaign", r.campaign}, {"kind", r.kind},
          {"computed", r.computed}, {"request", r.request}, {"result", r.result},
          {"points", r.points}};
}

FitService::FitService(JobStore& store, double debounce_seconds)
    : store_(store), debounce_(debounce_seconds) {}

FitService::~FitService() { stop(); }

void FitService::start() { thread_ = std::thread([this] { loop(); }); }

void FitService::stop() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void FitService::notify(const std::vector<std::string>& campaigns) {
  {
    std::lock_guard lock(mu_);
    if (campaigns.empty()) dirty_.insert("");
    dirty_.insert(campaigns.begin(), campaigns.end());
    last_notify_ = now_seconds();
  }
  cv_.notify_all();
}

int64_t FitService::rounds() const {
  std::lock_guard lock(mu_);
  return rounds_;
}

void FitService::loop() {
  std::unique_lock lock(mu_);
  while (!stop_) {
    if (dirty_.empty()) {
      cv_.wait(lock);
      continue;
    }
    const double quiet = now_seconds() - last_notify_;
    if (quiet < debounce_) {
      cv_.wait_for(lock, std::chrono::duration<double>(debounce_ - quiet));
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
        std::fprintf(stderr, "shearjam-server: refit of campaign '%s' failed: %s\n", c.c_str(),
                     e.what());
      }
    }
    lock.lock();
    ++rounds_;
  }
}

void FitService::refit_campaign(const std::string& campaign) {
  json base = {{"campaign", campaign}, {"auto", true}};
  // jammed_fraction first: scaling case A takes its phi_J from it.
  if (!model_points(store_, campaign, "jammed_fraction").empty()) {
    json r = base;
    r["model"] = "jammed_fraction";
    fit_now(r);
  }
  if (!model_points(store_, campaign, "scaling").empty()) {
    for (const char* c : {"A", "B"}) {
      if (c[0] == 'A' && !latest_phi_J(store_, campaign)) continue;
      json r = base;
      r["model"] = "scaling";
      r["case"] = c;
      fit_now(r);
    }
  }
  if (!model_points(store_, campaign, "frictional").empty()) {
    json r = base;
    r["model"] = "frictional";
    fit_now(r);
  }
}

Result<FitRecord> FitService::fit_now(const json& req) {
  if (!req.is_object()) return Error{"", "fit request must be a JSON object"};
  static const std::set<std::string> allowed = {"model", "case", "campaign", "phi_range",
                                                "gamma_dot_range", "phi_J", "bootstrap", "auto"};
  for (auto it = req.begin(); it != req.end(); ++it)
    if (!allowed.count(it.key())) return Error{it.key(), "unknown field"};
  auto m = req.find("model");
  if (m == req.end() || !m->is_string())
    return Error{"model", "is required: jammed_fraction, scaling or frictional"};
  const fit::ModelInfo* model = fit::find_model(m->get<std::string>());
  if (!model)
    return Error{"model",
                 "must be " + fit::model_names_text() + " (got \"" + m->get<std::string>() + "\")"};
  fit::FitOptions opt;
  opt.model = model->name;
  std::string campaign;
  if (auto c = req.find("campaign"); c != req.end() && !c->is_null()) {
    if (!c->is_string()) return Error{"campaign", "must be a string"};
    campaign = c->get<std::string>();
  }
  if (auto c = req.find("case"); c != req.end() && !c->is_null()) {
    if (!c->is_string() || (*c != "A" && *c != "B")) return Error{"case", "must be \"A\" or \"B\""};
    if (model->cases.empty()) return Error{"case", "applies to the scaling model only"};
    opt.scaling_case = c->get<std::string>()[0];
  }
  auto phi_range = read_range(req, "phi_range");
  if (!phi_range) return phi_range.error();
  opt.phi_range = phi_range.value();
  auto gd_range = read_range(req, "gamma_dot_range");
  if (!gd_range) return gd_range.error();
  opt.gamma_dot_range = gd_range.value();
  if (auto b = req.find("bootstrap"); b != req.end() && !b->is_null()) {
    if (!b->is_number_integer() || b->get<int64_t>() < 0 || b->get<int64_t>() > 10000)
      return Error{"bootstrap", "must be an integer in [0, 10000]"};
    opt.bootstrap = int(b->get<int64_t>());
  }
  if (auto p = req.find("phi_J"); p != req.end() && !p->is_null()) {
    if (!p->is_number() || !(p->get<double>() > 0 && p->get<double>() < 1))
      return Error{"phi_J", "must be a number in (0, 1)"};
    opt.phi_J = p->get<double>();
  } else if (!model->cases.empty() && opt.scaling_case == 'A') {
    auto pj = latest_phi_J(store_, campaign);
    if (!pj)
      return Error{"phi_J", "case A needs phi_J: pass it, or fit jammed_fraction for campaign '" +
                                campaign + "' first"};
    opt.phi_J = pj->first;
    opt.phi_J_err = pj->second;
  }

  auto rows = model_points(store_, campaign, model->name);
  std::vector<fit::Point> points;
  json used = json::array();
  for (const auto& r : rows) {
    points.push_back(to_fit_point(r));
    used.push_back(to_json(r));
  }
  auto result = fit::fit(points, opt);
  if (!result) return result.error();

  FitRecord rec;
  rec.campaign = campaign;
  rec.kind = m->get<std::string>() +
             (model->cases.empty() ? std::string() : std::string("/") + opt.scaling_case);
  rec.request = req;
  if (opt.phi_J) rec.request["phi_J_used"] = *opt.phi_J;
  rec.result = spec::to_json(result.value());
  rec.points = used;
  rec.computed = now_seconds();
  rec.id = store_.save_fit(rec);
  return rec;
}

}  // namespace sj::server
