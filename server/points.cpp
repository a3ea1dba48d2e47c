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
    auto field = [&members = members](const char* mean_key, const char* err_key) {
      std::vector<double> m, e;
      for (const auto* j : members) {
        m.push_back(num(j->summary, mean_key));
        e.push_back(err_key ? num(j->summary, err_key) : 0.0);
      }
      return combine(m, e);
    };
    p.S_kin = field("S_kin", nullptr);
    p.P_kin = field("P_kin", nullptr);
    p.z = field("z", nullptr);
    // S, P, their covariance, the jammed fraction and the sample counts: one rule with the
    // CSV reader and the bootstrap (sj::fit::point_from_seeds).
    std::vector<fit::SeedValue> values;
    for (const auto* j : members) {
      const json& s = j->summary;
      SeedRow r;
      r.job = j->id;
      r.seed = j->seed;
      fit::SeedValue& v = r.value;
      v.S = num(s, "S");
      v.S_err = num(s, "S_err");
      v.P = num(s, "P");
      v.P_err = num(s, "P_err");
      v.S_P_cov = num(s, "S_P_cov");
      v.jammed_fraction = num(s, "jammed_fraction");
      // The jammed fraction's weight is its number of sampled states (jammed_samples; engines
      // before that field reported them as samples).
      double n = num(s, std::isfinite(v.jammed_fraction) && std::isfinite(num(s, "jammed_samples"))
                            ? "jammed_samples"
                            : "samples");
      v.samples = std::isfinite(n) && n > 0 ? (long long)(n) : 0;
      v.samples_effective = num(s, "jammed_samples_effective");
      p.job_ids.push_back(j->id);
      p.seeds.push_back(r);
      values.push_back(v);
    }
    fit::Point base;
    base.phi = p.phi, base.gamma_dot = p.gamma_dot, base.mu = p.mu, base.N = p.N;
    p.point = fit::point_from_seeds(base, std::move(values));
    auto opt = [](double v) { return std::isfinite(v) ? std::optional(v) : std::nullopt; };
    p.S = {p.point.S, p.point.S_err};
    p.P = {p.point.P, p.point.P_err};
    p.jammed_fraction = opt(p.point.jammed_fraction);
    p.samples = p.point.samples;
    p.samples_effective = opt(p.point.samples_effective);
    p.S_P_cov = opt(p.point.S_P_cov);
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
      const fit::SeedValue& v = r.value;
      out += g17(v.S) + "," + g17(v.S_err) + "," + g17(v.P) + "," + g17(v.P_err) + ",";
      out += g17(v.jammed_fraction) + "," + std::to_string(v.samples) + ",";
      out += g17(v.samples_effective) + "," + g17(v.S_P_cov) + ",";
      out += p.protocol.id + "," + std::to_string(r.seed) + "," + std::to_string(r.job) + "\n";
    }
  }
  return out;
}

fit::Point to_fit_point(const PointRow& p) { return p.point; }

}  // namespace sj::server
