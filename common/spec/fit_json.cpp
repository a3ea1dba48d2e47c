// JSON of FitResult and Point (spec/interfaces.md "Fit result JSON"). Non-finite numbers become
// null: a value the fit could not determine is absent information, never NaN in the output.
#include "common/spec/fit_json.hpp"

#include <cmath>

#include "common/fit/registry.hpp"

namespace sj::spec {
namespace {

using nlohmann::json;

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json value_json(const fit::ParamValue& v) {
  return {{"value", number(v.value)}, {"stderr", number(v.stderr_)}};
}

json stability_json(const fit::Stability& st) {
  json scan = json::array();
  for (const fit::ScanEntry& e : st.scan) {
    json window = json::object();
    for (const auto& [key, range] : e.window) {
      json jr = json::array();
      for (double v : range) jr.push_back(number(v));
      window[key] = std::move(jr);
    }
    json params = json::object();
    for (const auto& [name, v] : e.params) params[name] = value_json(v);
    scan.push_back({{"label", e.label},
                    {"window", std::move(window)},
                    {"n_points", e.n_points},
                    {"converged", e.converged},
                    {"judged", e.judged},
                    {"params", std::move(params)}});
  }
  return {{"scan", std::move(scan)}, {"unstable", st.unstable}, {"moved", st.moved}};
}

}  // namespace

json to_json(const fit::FitResult& r) {
  json params = json::object();
  for (const auto& [name, v] : r.params) {
    json p = {{"value", number(v.value)},
              {"stderr", number(v.stderr_)},
              {"stderr_scaled", number(v.stderr_scaled)}};
    if (v.fixed) p["fixed"] = true;
    if (v.derived) p["derived"] = true;
    if (v.bootstrap_stderr) p["bootstrap_stderr"] = number(*v.bootstrap_stderr);
    params[name] = std::move(p);
  }
  json cov = json::object();
  for (const auto& [a, row] : r.covariance) {
    json jr = json::object();
    for (const auto& [b, c] : row) jr[b] = number(c);
    cov[a] = std::move(jr);
  }
  json window = json::object();
  for (const auto& [key, range] : r.window) {
    json jr = json::array();
    for (double v : range) jr.push_back(number(v));
    window[key] = std::move(jr);
  }
  // The parameter order of interfaces.md is kept as "param_order": nlohmann objects sort keys.
  json order = json::array();
  for (const auto& [name, v] : r.params) order.push_back(name);
  json out = {{"model", r.model},
              {"case", r.fit_case.empty() ? json(nullptr) : json(r.fit_case)},
              {"params", std::move(params)},
              {"param_order", std::move(order)},
              {"covariance", std::move(cov)},
              {"chi2_dof", number(r.chi2_dof)},
              {"chi2", number(r.chi2)},
              {"dof", r.dof},
              {"p_value", r.dof > 0 ? number(r.p_value) : json(nullptr)},
              {"errors", r.errors},
              {"corrections", r.corrections},
              {"n_points", r.n_points},
              {"window", std::move(window)},
              {"converged", r.converged},
              {"message", r.message}};
  if (!r.sp_correlation.empty()) out["sp_correlation"] = r.sp_correlation;
  if (r.stability) out["stability"] = stability_json(*r.stability);
  if (r.profile) {
    json phi = json::array(), chi2 = json::array();
    for (double v : r.profile->phi_J) phi.push_back(number(v));
    for (double v : r.profile->chi2) chi2.push_back(number(v));
    out["profile"] = {{"phi_J", std::move(phi)}, {"chi2", std::move(chi2)}};
  }
  return out;
}

json to_json(const fit::Point& p) {
  json j = {{"phi", number(p.phi)},
            {"gamma_dot", number(p.gamma_dot)},
            {"mu", number(p.mu)},
            {"N", p.N},
            {"S", number(p.S)},
            {"S_err", number(p.S_err)},
            {"P", number(p.P)},
            {"P_err", number(p.P_err)},
            {"jammed_fraction", number(p.jammed_fraction)},
            {"samples", p.samples},
            {"samples_effective", number(p.samples_effective)},
            {"S_P_cov", number(p.S_P_cov)}};
  if (!p.seeds.empty()) {
    json seeds = json::array();
    for (const fit::SeedValue& s : p.seeds) {
      seeds.push_back({{"S", number(s.S)},
                       {"S_err", number(s.S_err)},
                       {"P", number(s.P)},
                       {"P_err", number(s.P_err)},
                       {"S_P_cov", number(s.S_P_cov)},
                       {"jammed_fraction", number(s.jammed_fraction)},
                       {"samples", s.samples},
                       {"samples_effective", number(s.samples_effective)}});
    }
    j["seeds"] = std::move(seeds);
  }
  return j;
}

json models_json() {
  json out = json::array();
  for (const fit::ModelInfo& m : fit::models()) {
    out.push_back(
        {{"name", m.name},
         {"summary", m.summary},
         {"params", m.param_names},
         {"cases", m.cases},
         {"filter", {{"method", m.filter.method}, {"mu", fit::mu_filter_name(m.filter.mu)}}}});
  }
  return out;
}

}  // namespace sj::spec
