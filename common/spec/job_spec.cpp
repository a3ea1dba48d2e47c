// Job-spec validation: one reader per field type, each failure names the JSON path.
#include "common/spec/job_spec.hpp"

#include <cmath>
#include <limits>
#include <set>

#include "common/dem/run.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/stability.hpp"
#include "common/util/sha256.hpp"

#ifndef SJ_ENGINE_VERSION
#define SJ_ENGINE_VERSION "dev"
#endif

namespace sj::spec {
namespace {

using nlohmann::json;

constexpr int64_t kMaxN = 4'000'000;       // beyond this one job is not a sane unit of work
constexpr double kMaxStrain = 1e4;
constexpr double kMaxGammaDot = 1.0;       // past ~1 the soft-disk model no longer describes grains

Error err(const std::string& field, const std::string& msg) { return Error{field, msg}; }

dem::ContactParams to_dem(const ContactSpec& c) {
  dem::ContactParams p;
  p.k_n = c.k_n;
  p.eta_n = c.eta_n;
  p.k_t = c.k_t;
  p.eta_t = c.eta_t;
  p.mu = c.mu;
  return p;
}

ContactSpec from_dem(const dem::ContactParams& p) {
  return ContactSpec{p.k_n, p.eta_n, p.k_t, p.eta_t, p.mu};
}

std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

// Rejects keys outside `allowed`, naming the first unknown one.
std::optional<Error> check_keys(const json& obj, const std::set<std::string>& allowed,
                                const std::string& prefix) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (!allowed.count(it.key())) {
      return err(join(prefix, it.key()), "unknown field");
    }
  }
  return std::nullopt;
}

// A finite number. `present` tells whether the key existed.
std::optional<Error> read_number(const json& obj, const std::string& key, const std::string& path,
                                 double& out, bool required, bool* present = nullptr) {
  auto it = obj.find(key);
  if (present) *present = it != obj.end();
  if (it == obj.end() || it->is_null()) {
    if (required) return err(path, "is required");
    return std::nullopt;
  }
  if (!it->is_number()) return err(path, "must be a number");
  double v = it->get<double>();
  if (!std::isfinite(v)) return err(path, "must be finite");
  out = v;
  return std::nullopt;
}

std::optional<Error> read_integer(const json& obj, const std::string& key, const std::string& path,
                                  int64_t& out, bool required) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) {
    if (required) return err(path, "is required");
    return std::nullopt;
  }
  if (it->is_number_integer()) {
    if (it->is_number_unsigned() && it->get<uint64_t>() > uint64_t(std::numeric_limits<int64_t>::max()))
      return err(path, "is too large");
    out = it->get<int64_t>();
    return std::nullopt;
  }
  if (it->is_number_float()) {
    double v = it->get<double>();
    if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 9.0e15) {
      out = int64_t(v);
      return std::nullopt;
    }
    return err(path, "must be an integer");
  }
  return err(path, "must be an integer");
}

std::optional<Error> in_range(const std::string& path, double v, double lo, bool lo_open, double hi,
                              bool hi_open) {
  bool ok_lo = lo_open ? v > lo : v >= lo;
  bool ok_hi = hi_open ? v < hi : v <= hi;
  if (ok_lo && ok_hi) return std::nullopt;
  char buf[160];
  std::snprintf(buf, sizeof buf, "must be in %s%g, %g%s (got %.17g)", lo_open ? "(" : "[", lo, hi,
                hi_open ? ")" : "]", v);
  return err(path, buf);
}

std::optional<Error> parse_contact(const json& c, ContactSpec& p, const std::string& prefix) {
  if (!c.is_object()) return err(prefix, "must be an object");
  if (auto e = check_keys(c, {"k_n", "eta_n", "k_t", "eta_t"}, prefix)) return e;
  struct Field { const char* key; double* dst; bool positive; };
  Field fields[] = {{"k_n", &p.k_n, true},
                    {"eta_n", &p.eta_n, false},
                    {"k_t", &p.k_t, false},
                    {"eta_t", &p.eta_t, false}};
  for (const auto& f : fields) {
    std::string path = join(prefix, f.key);
    if (auto e = read_number(c, f.key, path, *f.dst, false)) return e;
    if (auto e = in_range(path, *f.dst, 0.0, f.positive, 1e6, false)) return e;
  }
  return std::nullopt;
}

std::optional<Error> parse_qs(const json& q, JobSpec& s) {
  if (!q.is_object()) return err("qs", "must be an object");
  if (auto e = check_keys(q, {"dgamma", "e_th", "f_tol", "relax", "s_th", "max_relax_steps"}, "qs"))
    return e;
  if (auto e = read_integer(q, "max_relax_steps", "qs.max_relax_steps", s.qs.max_relax_steps, false)) return e;
  if (s.qs.max_relax_steps < 1 || s.qs.max_relax_steps > 1'000'000'000)
    return err("qs.max_relax_steps", "must be in [1, 1e9]");
  if (auto e = read_number(q, "dgamma", "qs.dgamma", s.qs.dgamma, false)) return e;
  if (auto e = in_range("qs.dgamma", s.qs.dgamma, 0.0, true, 0.01, false)) return e;
  if (auto e = read_number(q, "e_th", "qs.e_th", s.qs.e_th, false)) return e;
  if (auto e = in_range("qs.e_th", s.qs.e_th, 0.0, true, 1.0, false)) return e;
  // Below ~1e-13 the force sums' rounding (forces ~ k_n delta ~ 0.1, 8 terms) can keep a balanced
  // state from ever passing; above 1e-3 a "relaxed" state is not balanced.
  if (auto e = read_number(q, "f_tol", "qs.f_tol", s.qs.f_tol, false)) return e;
  if (auto e = in_range("qs.f_tol", s.qs.f_tol, 1e-13, false, 1e-3, false)) return e;
  if (auto e = read_number(q, "s_th", "qs.s_th", s.qs.s_th, false)) return e;
  if (auto e = in_range("qs.s_th", s.qs.s_th, 0.0, true, 1.0, false)) return e;
  if (auto it = q.find("relax"); it != q.end()) {
    if (!it->is_string()) return err("qs.relax", "must be \"damped\" or \"fire\"");
    std::string r = it->get<std::string>();
    if (r == "damped") s.qs.relax = Relaxation::kDamped;
    else if (r == "fire") s.qs.relax = Relaxation::kFire;
    else return err("qs.relax", "must be \"damped\" or \"fire\" (got \"" + r + "\")");
  }
  return std::nullopt;
}

std::optional<Error> parse_campaign(const json& j, JobSpec& s) {
  auto it = j.find("campaign");
  if (it == j.end() || it->is_null()) return std::nullopt;
  if (!it->is_string()) return err("campaign", "must be a string");
  s.campaign = it->get<std::string>();
  if (s.campaign.empty() || s.campaign.size() > 100)
    return err("campaign", "must have 1 to 100 characters");
  for (char ch : s.campaign) {
    bool ok = std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.';
    if (!ok) return err("campaign", "may hold only letters, digits, '_', '-' and '.'");
  }
  return std::nullopt;
}

std::optional<Error> parse_into(const json& j, JobSpec& s, const ParseOptions& options) {
  if (!j.is_object()) return err("", "job spec must be a JSON object");
  if (auto e = check_keys(j, {"phi", "gamma_dot", "mu", "N", "method", "seed", "strain_transient",
                              "strain_measure", "dt", "qs", "contact", "campaign", "series_blocks",
                              "target_rel_error"},
                          ""))
    return e;

  if (auto it = j.find("method"); it != j.end() && !it->is_null()) {
    if (!it->is_string()) return err("method", "must be \"sllod\" or \"qs\"");
    std::string m = it->get<std::string>();
    if (m == "sllod") s.method = Method::kSllod;
    else if (m == "qs") s.method = Method::kQuasiStatic;
    else return err("method", "must be \"sllod\" or \"qs\" (got \"" + m + "\")");
  }
  const bool qs = s.method == Method::kQuasiStatic;

  if (auto e = read_number(j, "phi", "phi", s.phi, true)) return e;
  if (auto e = in_range("phi", s.phi, 0.0, true, 1.0, true)) return e;

  if (auto e = read_integer(j, "N", "N", s.N, true)) return e;
  if (options.any_N) {
    if (s.N < 2) return err("N", "must be >= 2 (got " + std::to_string(s.N) + ")");
  } else if (s.N < 4 || s.N % 4 != 0) {
    return err("N", "must be a multiple of 4 and >= 4 (got " + std::to_string(s.N) + ")");
  }
  if (s.N > kMaxN) return err("N", "must be <= " + std::to_string(kMaxN));
  // A seeded job's box must hold the neighbour list; an --init file's box is checked by the engine.
  if (!options.any_N) {
    if (auto st = dem::check_seeded_box(s.N, s.phi); !st.ok()) return st.error();
  }

  bool has_gdot = false;
  if (auto e = read_number(j, "gamma_dot", "gamma_dot", s.gamma_dot, false, &has_gdot)) return e;
  if (qs) {
    if (has_gdot && s.gamma_dot != 0.0) return err("gamma_dot", "must be absent or 0 for method \"qs\"");
    s.gamma_dot = 0.0;
  } else {
    if (!has_gdot) return err("gamma_dot", "is required for method \"sllod\"");
    if (auto e = in_range("gamma_dot", s.gamma_dot, 0.0, true, kMaxGammaDot, false)) return e;
  }

  if (auto e = read_number(j, "mu", "mu", s.mu, false)) return e;
  if (auto e = in_range("mu", s.mu, 0.0, false, 1e3, false)) return e;

  int64_t seed = 0;
  if (auto e = read_integer(j, "seed", "seed", seed, false)) return e;
  if (seed < 0) return err("seed", "must be >= 0");
  s.seed = uint64_t(seed);

  if (auto e = read_number(j, "strain_transient", "strain_transient", s.strain_transient, false)) return e;
  if (auto e = in_range("strain_transient", s.strain_transient, 0.0, false, kMaxStrain, false)) return e;
  if (auto e = read_number(j, "strain_measure", "strain_measure", s.strain_measure, false)) return e;
  if (auto e = in_range("strain_measure", s.strain_measure, 0.0, true, kMaxStrain, false)) return e;

  int64_t blocks = s.series_blocks;
  if (auto e = read_integer(j, "series_blocks", "series_blocks", blocks, false)) return e;
  if (blocks < 4 || blocks > 100000) return err("series_blocks", "must be in [4, 100000]");
  s.series_blocks = int(blocks);

  if (auto it = j.find("contact"); it != j.end() && !it->is_null()) {
    if (auto e = parse_contact(*it, s.contact, "contact")) return e;
  }
  s.contact.mu = s.mu;

  s.dt = default_dt(to_dem(s.contact));
  if (auto e = read_number(j, "dt", "dt", s.dt, false)) return e;
  const double dt_max = dem::dt_stability_limit(to_dem(s.contact));
  if (!(s.dt > 0)) return err("dt", "must be > 0");
  if (s.dt > dt_max) {
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "%.6g is past the stability limit %.6g for these contact constants%s "
                  "(docs/engine.md \"Time step\")",
                  s.dt, dt_max, s.mu > 0 ? " with friction (spin modes of sticking contacts)" : "");
    return err("dt", buf);
  }

  if (auto it = j.find("target_rel_error"); it != j.end() && !it->is_null()) {
    double t = 0;
    if (auto e = read_number(j, "target_rel_error", "target_rel_error", t, true)) return e;
    if (auto e = in_range("target_rel_error", t, 0.0, true, 1.0, false)) return e;
    s.target_rel_error = t;
  }

  if (auto it = j.find("qs"); it != j.end() && !it->is_null()) {
    if (!qs) return err("qs", "is only allowed with method \"qs\"");
    if (auto e = parse_qs(*it, s)) return e;
  }

  const double block_strain = s.strain_measure / s.series_blocks;
  const double strain_per_step = qs ? s.qs.dgamma : s.gamma_dot * s.dt;
  if (block_strain < strain_per_step) {
    return err(qs ? "qs.dgamma" : "series_blocks",
               "one output block (strain_measure/series_blocks) must span at least one step");
  }
  return parse_campaign(j, s);
}

}  // namespace

const char* engine_version() { return SJ_ENGINE_VERSION; }

double default_dt(const dem::ContactParams& contact) {
  const double nominal = contact.mu > 0 ? 0.025 : 0.05;
  const double limit = dem::dt_stability_limit(contact);
  if (nominal <= limit) return nominal;
  // Two significant digits, rounded down, so the default stays inside the limit.
  const double scale = std::pow(10.0, std::floor(std::log10(limit)) - 1);
  return std::floor(limit / scale) * scale;
}

const char* method_name(Method m) { return m == Method::kSllod ? "sllod" : "qs"; }

Result<JobSpec> parse_job_spec(const json& j, ParseOptions options) {
  JobSpec s;
  if (auto e = parse_into(j, s, options)) return *e;
  return s;
}

Result<dem::ContactParams> parse_contact_params(const json& c, const std::string& prefix) {
  ContactSpec p = from_dem(dem::ContactParams{});
  if (auto e = parse_contact(c, p, prefix)) return *e;
  return to_dem(p);
}

json to_json(const JobSpec& s) {
  json j = {{"phi", s.phi},
            {"gamma_dot", s.gamma_dot},
            {"mu", s.mu},
            {"N", s.N},
            {"method", method_name(s.method)},
            {"seed", s.seed},
            {"strain_transient", s.strain_transient},
            {"strain_measure", s.strain_measure},
            {"dt", s.dt},
            {"series_blocks", s.series_blocks},
            {"contact",
             {{"k_n", s.contact.k_n}, {"eta_n", s.contact.eta_n}, {"k_t", s.contact.k_t}, {"eta_t", s.contact.eta_t}}}};
  if (s.method == Method::kQuasiStatic) {
    j["qs"] = {{"dgamma", s.qs.dgamma},
               {"e_th", s.qs.e_th},
               {"f_tol", s.qs.f_tol},
               {"s_th", s.qs.s_th},
               {"relax", s.qs.relax == Relaxation::kFire ? "fire" : "damped"},
               {"max_relax_steps", s.qs.max_relax_steps}};
  }
  if (s.target_rel_error) j["target_rel_error"] = *s.target_rel_error;
  if (!s.campaign.empty()) j["campaign"] = s.campaign;
  return j;
}

std::string canonical_key(const JobSpec& s) {
  json j = to_json(s);
  j.erase("campaign");
  j["engine_version"] = engine_version();
  // nlohmann::json objects are key-sorted and doubles dump round-trip exact: a canonical text.
  return sha256_hex(j.dump());
}

dem::RunConfig to_run_config(const JobSpec& s) {
  dem::RunConfig c;
  c.method = s.method == Method::kQuasiStatic ? dem::Method::kQuasiStatic : dem::Method::kSllod;
  c.N = s.N;
  c.phi = s.phi;
  c.gamma_dot = s.gamma_dot;
  c.seed = s.seed;
  c.contact = to_dem(s.contact);
  c.contact.mu = s.mu;
  c.strain_transient = s.strain_transient;
  c.strain_measure = s.strain_measure;
  c.dt = s.dt;
  c.qs.dgamma = s.qs.dgamma;
  c.qs.e_th = s.qs.e_th;
  c.qs.f_tol = s.qs.f_tol;
  c.qs.relax = s.qs.relax == Relaxation::kFire ? dem::Relaxation::kFire : dem::Relaxation::kDamped;
  c.qs.s_th = s.qs.s_th;
  c.qs.max_relax_steps = s.qs.max_relax_steps;
  c.series_blocks = s.series_blocks;
  c.target_rel_error = s.target_rel_error;
  return c;
}

}  // namespace sj::spec
