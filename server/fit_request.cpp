// Fit request validation and point selection (docs/service.md "Fits").
#include "server/fit_request.hpp"

#include <algorithm>
#include <map>
#include <set>

#include "common/fit/registry.hpp"
#include "common/util/sha256.hpp"

namespace sj::server {
namespace {

using nlohmann::json;

Result<std::optional<std::pair<double, double>>> read_range(const json& req, const char* key) {
  auto it = req.find(key);
  if (it == req.end() || it->is_null()) return std::optional<std::pair<double, double>>{};
  if (!it->is_array() || it->size() != 2 || !(*it)[0].is_number() || !(*it)[1].is_number())
    return Error{key, "must be [lo, hi] with two numbers"};
  double lo = (*it)[0].get<double>(), hi = (*it)[1].get<double>();
  if (!(lo < hi)) return Error{key, "must have lo < hi"};
  return std::optional<std::pair<double, double>>{std::pair{lo, hi}};
}

bool in(const std::optional<std::pair<double, double>>& r, double v) {
  return !r || (v >= r->first && v <= r->second);
}

}  // namespace

bool model_accepts(const std::string& model, const PointRow& p) {
  const fit::ModelInfo* m = fit::find_model(model);
  return m && m->filter.accepts(p.method, p.mu);
}

std::string FitRequest::kind() const { return scaling_case ? model + "/" + scaling_case : model; }

Result<FitRequest> parse_fit_request(const json& req) {
  if (!req.is_object()) return Error{"", "fit request must be a JSON object"};
  static const std::set<std::string> allowed = {
      "model", "case",      "campaign", "phi_range",   "gamma_dot_range",
      "phi_J", "bootstrap", "protocol", "corrections", "omega"};
  for (auto it = req.begin(); it != req.end(); ++it)
    if (!allowed.count(it.key())) return Error{it.key(), "unknown field"};
  FitRequest r;
  r.raw = req;
  auto m = req.find("model");
  if (m == req.end() || !m->is_string())
    return Error{"model", "is required: " + fit::model_names_text()};
  r.model = m->get<std::string>();
  const fit::ModelInfo* model = fit::find_model(r.model);
  if (!model)
    return Error{"model", "must be " + fit::model_names_text() + " (got \"" + r.model + "\")"};
  if (auto c = req.find("campaign"); c != req.end() && !c->is_null()) {
    if (!c->is_string()) return Error{"campaign", "must be a string"};
    r.campaign = c->get<std::string>();
  }
  if (auto c = req.find("case"); c != req.end() && !c->is_null()) {
    if (model->cases.empty()) return Error{"case", "model " + r.model + " has no cases"};
    if (!c->is_string() || std::find(model->cases.begin(), model->cases.end(),
                                     c->get<std::string>()) == model->cases.end())
      return Error{"case", "must be one of the cases of " + r.model};
    r.scaling_case = c->get<std::string>()[0];
  } else if (!model->cases.empty()) {
    r.scaling_case = model->cases.front()[0];
  }
  auto phi_range = read_range(req, "phi_range");
  if (!phi_range) return phi_range.error();
  r.phi_range = phi_range.value();
  auto gd_range = read_range(req, "gamma_dot_range");
  if (!gd_range) return gd_range.error();
  r.gamma_dot_range = gd_range.value();
  if (auto b = req.find("bootstrap"); b != req.end() && !b->is_null()) {
    if (!b->is_number_integer() || b->get<int64_t>() < 0 || b->get<int64_t>() > 10000)
      return Error{"bootstrap", "must be an integer in [0, 10000]"};
    r.bootstrap = int(b->get<int64_t>());
  }
  if (auto p = req.find("phi_J"); p != req.end() && !p->is_null()) {
    if (!p->is_number() || !(p->get<double>() > 0 && p->get<double>() < 1))
      return Error{"phi_J", "must be a number in (0, 1)"};
    r.phi_J = p->get<double>();
  }
  if (auto p = req.find("protocol"); p != req.end() && !p->is_null()) {
    if (!p->is_string() || p->get<std::string>().empty())
      return Error{"protocol", "must be a protocol id (the \"protocol\" of GET /api/points)"};
    r.protocol = p->get<std::string>();
  }
  if (auto c = req.find("corrections"); c != req.end() && !c->is_null()) {
    if (!c->is_boolean()) return Error{"corrections", "must be true or false"};
    r.corrections = c->get<bool>();
  }
  if (auto w = req.find("omega"); w != req.end() && !w->is_null()) {
    if (!w->is_number()) return Error{"omega", "must be a number"};
    r.omega = w->get<double>();
  }
  return r;
}

Result<PointSelection> select_points(const std::vector<PointRow>& all, const FitRequest& req,
                                     const std::optional<std::string>& protocol) {
  struct Count {
    size_t points = 0, jobs = 0;
  };
  std::map<std::string, Count> counts;
  for (const auto& p : all) {
    if (!model_accepts(req.model, p)) continue;
    counts[p.protocol.id].points++;
    counts[p.protocol.id].jobs += p.job_ids.size();
  }
  PointSelection sel;
  std::optional<std::string> chosen = protocol ? protocol : req.protocol;
  if (chosen && !protocol && !counts.count(*chosen)) {
    return Error{"protocol", "no " + req.model + " points of protocol " + *chosen +
                                 " in campaign '" + req.campaign + "'"};
  }
  if (!chosen) {
    for (const auto& [id, c] : counts) {
      const Count& best = chosen ? counts[*chosen] : Count{};
      if (!chosen || c.points > best.points || (c.points == best.points && c.jobs > best.jobs))
        chosen = id;
    }
  }
  if (!chosen) return sel;
  sel.protocol = *chosen;
  for (const auto& [id, c] : counts)
    if (id != *chosen) sel.other_protocols.push_back(id);
  for (const auto& p : all) {
    if (!model_accepts(req.model, p) || p.protocol.id != *chosen) continue;
    if (!in(req.phi_range, p.phi)) continue;
    // QS points have no shear rate: a rate window only concerns SLLOD points.
    if (p.method == "sllod" && !in(req.gamma_dot_range, p.gamma_dot)) continue;
    sel.protocol_fields = p.protocol.fields;
    sel.jobs.insert(sel.jobs.end(), p.job_ids.begin(), p.job_ids.end());
    sel.rows.push_back(p);
  }
  std::sort(sel.jobs.begin(), sel.jobs.end());
  sel.fingerprint = sha256_hex(json(sel.jobs).dump()).substr(0, 16);
  return sel;
}

}  // namespace sj::server
