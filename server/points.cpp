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
  Combined c;
  const double n = double(means.size());
  if (means.empty()) return {std::nan(""), std::nan("")};
  double sum = 0, err2 = 0;
  for (size_t i = 0; i < means.size(); ++i) {
    sum += means[i];
    err2 += std::isfinite(errs[i]) ? errs[i] * errs[i] : 0.0;
  }
  c.mean = sum / n;
  double stat = std::sqrt(err2) / n;
  double scatter = 0;
  if (means.size() >= 2) {
    double ss = 0;
    for (double m : means) ss += (m - c.mean) * (m - c.mean);
    scatter = std::sqrt(ss / (n - 1)) / std::sqrt(n);
  }
  // Seeds are independent samples of the same point: when they scatter more than their own error
  // bars say, the bars were too small (too few decorrelated blocks), so trust the scatter.
  c.err = std::max(stat, scatter);
  return c;
}

std::vector<PointRow> aggregate_points(const std::vector<DoneJob>& jobs, const PointFilter& f) {
  using Key = std::tuple<std::string, std::string, double, double, double, int64_t>;
  std::map<Key, std::vector<const DoneJob*>> groups;
  std::map<std::string, Protocol> protocols;
  for (const auto& j : jobs) {
    if (!j.summary.is_object()) continue;
    if (f.method && j.method != *f.method) continue;
    if (f.mu && j.mu != *f.mu) continue;
    Protocol proto = protocol_of(j.spec, j.engine_version);
    if (f.protocol && proto.id != *f.protocol) continue;
    groups[Key{j.method, proto.id, j.mu, j.gamma_dot, j.phi, j.N}].push_back(&j);
    protocols.emplace(proto.id, std::move(proto));
  }
  std::vector<PointRow> out;
  for (const auto& [key, members] : groups) {
    PointRow p;
    p.method = std::get<0>(key);
    p.protocol = protocols.at(std::get<1>(key));
    p.mu = std::get<2>(key);
    p.gamma_dot = std::get<3>(key);
    p.phi = std::get<4>(key);
    p.N = std::get<5>(key);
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
    double jf_weighted = 0, jf_weight = 0, eff_sum = 0, cov_sum = 0;
    bool all_cov = true;
    for (const auto* j : members) {
      const json& s = j->summary;
      SeedRow r;
      r.job = j->id;
      r.seed = j->seed;
      r.S = num(s, "S");
      r.S_err = num(s, "S_err");
      r.P = num(s, "P");
      r.P_err = num(s, "P_err");
      const double samples = num(s, "samples");
      if (std::isfinite(samples)) r.samples = int64_t(samples);
      if (const double c = num(s, "S_P_cov"); std::isfinite(c)) r.S_P_cov = c;
      p.job_ids.push_back(j->id);
      p.samples += r.samples;
      all_cov = all_cov && r.S_P_cov;
      if (r.S_P_cov) cov_sum += *r.S_P_cov;
      const double jf = num(s, "jammed_fraction");
      if (std::isfinite(jf)) {
        r.jammed_fraction = jf;
        // Weighted by the configurations each seed sampled: the pooled fraction over all of them.
        double w = num(s, "jammed_samples");
        if (!std::isfinite(w) || w <= 0) w = std::isfinite(samples) && samples > 0 ? samples : 1;
        jf_weighted += jf * w;
        jf_weight += w;
        // Engines before the effective count report none: their sampled states count as
        // independent, as before (docs/service.md says so).
        double eff = num(s, "jammed_samples_effective");
        if (!std::isfinite(eff) || eff < 0) eff = w;
        r.samples_effective = eff;
        eff_sum += eff;
      }
      p.seeds.push_back(r);
    }
    if (jf_weight > 0) {
      p.jammed_fraction = jf_weighted / jf_weight;
      p.samples_effective = eff_sum;
    }
    // The point's S and P are plain means of n seeds, so cov(mean S, mean P) = sum cov_i / n^2.
    const double n = double(members.size());
    if (all_cov) p.S_P_cov = cov_sum / (n * n);
    out.push_back(std::move(p));
  }
  return out;
}

namespace {

json optional_json(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? json(*v) : json(nullptr);
}

std::string optional_csv(const std::optional<double>& v) { return v ? g17(*v) : ""; }

}  // namespace

json to_json(const PointRow& p) {
  json seeds = json::array();
  for (const auto& r : p.seeds) seeds.push_back(r.seed);
  json j = {{"phi", p.phi},
            {"gamma_dot", p.gamma_dot},
            {"mu", p.mu},
            {"N", p.N},
            {"method", p.method},
            {"protocol", p.protocol.id},
            {"protocol_fields", p.protocol.fields},
            {"S", combined_json(p.S)},
            {"S_err", combined_json({p.S.err, 0})},
            {"P", combined_json(p.P)},
            {"P_err", combined_json({p.P.err, 0})},
            {"S_kin", combined_json(p.S_kin)},
            {"P_kin", combined_json(p.P_kin)},
            {"z", combined_json(p.z)},
            {"samples", p.samples},
            {"samples_effective", optional_json(p.samples_effective)},
            {"S_P_cov", optional_json(p.S_P_cov)},
            {"seeds", p.job_ids.size()},
            {"seed_values", seeds},
            {"jobs", p.job_ids}};
  j["jammed_fraction"] = optional_json(p.jammed_fraction);
  return j;
}

namespace {

constexpr const char* kCsvHeader =
    "phi,gamma_dot,mu,N,S,S_err,P,P_err,jammed_fraction,samples,samples_effective,S_P_cov,protocol";

std::string state_cells(const PointRow& p) {
  return g17(p.phi) + "," + g17(p.gamma_dot) + "," + g17(p.mu) + "," + std::to_string(p.N) + ",";
}

}  // namespace

std::string to_csv(const std::vector<PointRow>& rows) {
  std::string out = std::string(kCsvHeader) + "\n";
  for (const auto& p : rows) {
    out += state_cells(p);
    out += g17(p.S.mean) + "," + g17(p.S.err) + "," + g17(p.P.mean) + "," + g17(p.P.err) + ",";
    out += optional_csv(p.jammed_fraction) + "," + std::to_string(p.samples) + ",";
    out += optional_csv(p.samples_effective) + "," + optional_csv(p.S_P_cov) + ",";
    out += p.protocol.id + "\n";
  }
  return out;
}

std::string to_seed_csv(const std::vector<PointRow>& rows) {
  std::string out = std::string(kCsvHeader) + ",seed,job\n";
  for (const auto& p : rows) {
    for (const auto& r : p.seeds) {
      out += state_cells(p);
      out += g17(r.S) + "," + g17(r.S_err) + "," + g17(r.P) + "," + g17(r.P_err) + ",";
      out += optional_csv(r.jammed_fraction) + "," + std::to_string(r.samples) + ",";
      out += optional_csv(r.samples_effective) + "," + optional_csv(r.S_P_cov) + ",";
      out += p.protocol.id + "," + std::to_string(r.seed) + "," + std::to_string(r.job) + "\n";
    }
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
