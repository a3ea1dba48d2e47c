// Job specification (spec/interfaces.md "Job specification"): parsing with field-named errors,
// canonical JSON with every default resolved, and the dedupe key. Shared by server and worker.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/dem/run.hpp"
#include "common/util/result.hpp"

namespace sj::spec {

// Engine version: part of the dedupe key, so a new engine never reuses an old engine's results.
const char* engine_version();

struct JobSpec {
  double phi = 0;
  double gamma_dot = 0;  // 0 for qs
  double mu = 0;
  int64_t N = 0;
  dem::Method method = dem::Method::kSllod;
  uint64_t seed = 0;
  double strain_transient = 1.0;
  double strain_measure = 2.0;
  double dt = 0.05;  // default_dt() unless given; see docs/engine.md for its cost/accuracy
  dem::QuasiStaticParams qs;
  dem::ContactParams contact;  // contact.mu mirrors mu
  int series_blocks = 100;
  std::optional<double> target_rel_error;  // stop once S is known to this relative error
  std::string campaign;  // grouping label, not physics (not in the dedupe key)
};

struct ParseOptions {
  // Validation configurations given with --init may hold any N >= 2 (N comes from the file).
  bool any_N = false;
};

// The engine's default time step for these contact constants: 0.05 without friction, 0.025 with
// (the spin modes of sticking contacts are stiffer, docs/engine.md "Time step"), or the
// stability limit rounded down to two digits where that is smaller.
double default_dt(const dem::ContactParams& contact);

// Validates every field; unknown fields, wrong types, non-finite and out-of-range values give an
// Error whose `field` names the JSON path ("qs.dgamma").
Result<JobSpec> parse_job_spec(const nlohmann::json& j, ParseOptions options = {});

// The "contact" object alone (also `forces --contact`); errors name `prefix.key`.
Result<dem::ContactParams> parse_contact_params(const nlohmann::json& c, const std::string& prefix);

// Canonical JSON: every field present with its resolved value (qs only for method "qs").
nlohmann::json to_json(const JobSpec& spec);

// Hex SHA-256 over the canonical physics and numerics (campaign excluded) plus engine_version().
std::string canonical_key(const JobSpec& spec);

// The engine's configuration for this spec (threads = 1, no init).
dem::RunConfig to_run_config(const JobSpec& spec);

const char* method_name(dem::Method m);

}  // namespace sj::spec
