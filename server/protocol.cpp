// Protocol id and fields of a stored job spec.
#include "server/protocol.hpp"

#include "common/util/sha256.hpp"

namespace sj::server {

Protocol protocol_of(const nlohmann::json& spec, const std::string& engine_version) {
  Protocol p;
  p.fields = spec.is_object() ? spec : nlohmann::json::object();
  // The state point and the seed vary within a protocol; the campaign is a label, not physics.
  for (const char* k : {"phi", "gamma_dot", "mu", "N", "seed", "campaign"}) p.fields.erase(k);
  // contact.mu mirrors mu in some specs: it is the state point too.
  if (p.fields.contains("contact") && p.fields["contact"].is_object())
    p.fields["contact"].erase("mu");
  p.fields["engine_version"] = engine_version;
  p.id = sha256_hex(p.fields.dump()).substr(0, 12);
  return p;
}

}  // namespace sj::server
