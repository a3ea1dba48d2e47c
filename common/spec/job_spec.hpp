// Job specification (docs/interfaces.md "Job specification"): parsing with field-named errors,
// canonical JSON with every default resolved, and the dedupe key. Shared by server and worker.
// The server includes this header, so it holds the spec's own value types and includes nothing
// of common/dem (docs/architecture.md rule 7); the engine's types appear only as forward
// declarations of the worker-side conversions at the end, defined in job_spec.cpp.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/util/result.hpp"

namespace sj::dem {
struct ContactParams;
struct RunConfig;
}  // namespace sj::dem

namespace sj::spec {

// Engine version: part of the dedupe key, so a new engine never reuses an old engine's results.
const char* engine_version();

enum class Method { kSllod, kQuasiStatic };
enum class Relaxation { kDamped, kFire };

// The "qs" object; these defaults are the spec's (docs/interfaces.md), copied into the engine's
// QuasiStaticParams by to_run_config.
struct QsSpec {
  double dgamma = 1e-6;  // affine strain step
  double e_th = 1e-7;    // kinetic energy per disk below which a relaxation may end
  double f_tol = 1e-9;   // ... and the largest net force (k_n sigma_0)
  Relaxation relax = Relaxation::kDamped;
  double s_th = 1e-6;    // a relaxed state counts as jammed when S > s_th
  int64_t max_relax_steps = 2000000;
};

// The "contact" object (units of k_n = sigma_0 = m_0 = 1 by default), plus the friction mu.
struct ContactSpec {
  double k_n = 1.0, eta_n = 1.0, k_t = 1.0, eta_t = 1.0;
  double mu = 0.0;
};

struct JobSpec {
  double phi = 0;
  double gamma_dot = 0;  // 0 for qs
  double mu = 0;
  int64_t N = 0;
  Method method = Method::kSllod;
  uint64_t seed = 0;
  double strain_transient = 1.0;
  double strain_measure = 2.0;
  double dt = 0.05;  // default_dt() unless given; see docs/engine.md for its cost/accuracy
  QsSpec qs;
  ContactSpec contact;  // contact.mu mirrors mu
  int series_blocks = 100;
  std::optional<double> target_rel_error;  // stop once S is known to this relative error
  std::string campaign;  // grouping label, not physics (not in the dedupe key)
};

struct ParseOptions {
  // Validation configurations given with --init may hold any N >= 2 (N comes from the file).
  bool any_N = false;
};

// Validates every field; unknown fields, wrong types, non-finite and out-of-range values give an
// Error whose `field` names the JSON path ("qs.dgamma").
Result<JobSpec> parse_job_spec(const nlohmann::json& j, ParseOptions options = {});

// Canonical JSON: every field present with its resolved value (qs only for method "qs").
nlohmann::json to_json(const JobSpec& spec);

// Hex SHA-256 over the canonical physics and numerics (campaign excluded) plus engine_version().
std::string canonical_key(const JobSpec& spec);

const char* method_name(Method m);

// Worker side: the engine's types are complete only where common/dem/run.hpp is included.

// The engine's configuration for this spec (threads = 1, no init).
dem::RunConfig to_run_config(const JobSpec& spec);

// The "contact" object alone (also `forces --contact`); errors name `prefix.key`.
Result<dem::ContactParams> parse_contact_params(const nlohmann::json& c, const std::string& prefix);

// The engine's default time step for these contact constants: 0.05 without friction, 0.025 with
// (the spin modes of sticking contacts are stiffer, docs/engine.md "Time step"), or the
// stability limit rounded down to two digits where that is smaller.
double default_dt(const dem::ContactParams& contact);

}  // namespace sj::spec
