// Seed aggregation of job summaries into state points, and their JSON/CSV forms.
#include "server/points.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <tuple>

namespace sj::server {
namespace {

using nlohmann::json;

double num(const json& s, const char* key) {
  auto it = s.find(key);
  return it != s.end() && it->is_number() ? it->get<double>() : std::nan("");
}

std::string g17(double v) {
  if (!std::isfinite(v)) return "";
  // The shortest of %.15g..%.17g that reads back as the same double: exact and readable.
  char buf[40];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

json combined_json(const Combined& c) {
  if (!std::isfinite(c.mean)) return nullptr;
  return c.mean;
}

}  // namespace

Combined combine(const std::vector<double>& means, const std::vector<double>& errs) {
  // One rule for the points and the fits' seed bootstrap: sj::fit::combine_seed_means.
  const fit::SeedMean c = fit::combine_seed_means(means, errs);
  return {c.mean, c.err};
}

std::vector<PointRow> aggregate_points(const std::vector<DoneJob>& jobs, const PointFilter& f) {
  using Key = std::tuple<std::string, double, double, double, int64_t>;
  std::map<Key, std::vector<const DoneJob*>> groups;
  for (const auto& j : jobs) {
    if (!j.summary.is_object()) continue;
    if (f.method && j.method != *f.method) continue;
    if (f.mu && j.mu != *f.mu) continue;
    groups[Key{j.method, j.mu, j.gamma_dot, j.phi, j.N}].push_back(&j);
  }
  std::vector<PointRow> out;
  for (const auto& [key, members] : groups) {
    PointRow p;
    p.method = std::get<0>(key);
    p.mu = std::get<1>(key);
    p.gamma_dot = std::get<2>(key);
    p.phi = std::get<3>(key);
    p.N = std::get<4>(key);
    auto field = [&](const char* mean_key, const char* err_key) {
      std::vector<double> m, e;
      for (const auto* j : members) {
        m.push_back(num(j->summary, mean_key));
        e.push_back(err_key ? num(j->summary, err_key) : 0.0);
      }
      return combine(m, e);
    };
    p.S = field("S", "S_err");
    p.P = field("P", "P_err");
    p.S_kin = field("S_kin", nullptr);
    p.P_kin = field("P_kin", nullptr);
    p.z = field("z", nullptr);
    double jf_weighted = 0, jf_weight = 0;
    for (const auto* j : members) {
      p.job_ids.push_back(j->id);
      double samples = num(j->summary, "samples");
      if (std::isfinite(samples)) p.samples += int64_t(samples);
      double jf = num(j->summary, "jammed_fraction");
      if (!std::isfinite(jf)) continue;
      // Weighted by the configurations each seed sampled: the pooled fraction over all of them.
      double w = num(j->summary, "jammed_samples");
      if (!std::isfinite(w) || w <= 0) w = std::isfinite(samples) && samples > 0 ? samples : 1;
      jf_weighted += jf * w;
      jf_weight += w;
    }
    if (jf_weight > 0) p.jammed_fraction = jf_weighted / jf_weight;
    out.push_back(std::move(p));
  }
  return out;
}

json to_json(const PointRow& p) {
  json j = {{"phi", p.phi},
            {"gamma_dot", p.gamma_dot},
            {"mu", p.mu},
            {"N", p.N},
            {"method", p.method},
            {"S", combined_json(p.S)},
            {"S_err", combined_json({p.S.err, 0})},
            {"P", combined_json(p.P)},
            {"P_err", combined_json({p.P.err, 0})},
            {"S_kin", combined_json(p.S_kin)},
            {"P_kin", combined_json(p.P_kin)},
            {"z", combined_json(p.z)},
            {"samples", p.samples},
            {"seeds", p.job_ids.size()},
            {"jobs", p.job_ids}};
  j["jammed_fraction"] = p.jammed_fraction ? json(*p.jammed_fraction) : json(nullptr);
  return j;
}

std::string to_csv(const std::vector<PointRow>& rows) {
  std::string out = "phi,gamma_dot,mu,N,S,S_err,P,P_err,jammed_fraction,samples\n";
  for (const auto& p : rows) {
    out += g17(p.phi) + "," + g17(p.gamma_dot) + "," + g17(p.mu) + "," + std::to_string(p.N) + ",";
    out += g17(p.S.mean) + "," + g17(p.S.err) + "," + g17(p.P.mean) + "," + g17(p.P.err) + ",";
    out += (p.jammed_fraction ? g17(*p.jammed_fraction) : "") + "," + std::to_string(p.samples);
    out += "\n";
  }
  return out;
}

fit::Point to_fit_point(const PointRow& p) {
  fit::Point q;
  q.phi = p.phi;
  q.gamma_dot = p.gamma_dot;
  q.mu = p.mu;
  q.N = p.N;
  q.S = p.S.mean;
  q.S_err = p.S.err;
  q.P = p.P.mean;
  q.P_err = p.P.err;
  q.jammed_fraction = p.jammed_fraction ? *p.jammed_fraction : std::nan("");
  q.samples = p.samples;
  return q;
}

}  // namespace sj::server
