// A job's protocol: everything in its resolved spec that is not the state point or the seed,
// plus the engine version. Only jobs of one protocol are averaged into a point or fitted
// together (docs/service.md "Points").
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace sj::server {

struct Protocol {
  std::string id;  // first 12 hex digits of SHA-256 of fields.dump()
  nlohmann::json
      fields;  // resolved spec minus phi, gamma_dot, mu, N, seed, campaign; + engine_version
};

// `spec` is the stored canonical spec (sj::spec::to_json); key-sorted JSON makes the text
// canonical.
Protocol protocol_of(const nlohmann::json& spec, const std::string& engine_version);

}  // namespace sj::server
