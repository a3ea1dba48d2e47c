// The job spec as a submitter sends it: JSON text -> parse_job_spec (both the seeded and the
// --init rules) -> canonical JSON -> dedupe key. Beyond "no crash, no sanitizer report", the
// canonical form must be a fixed point: it parses again, to the same canonical JSON and key
// (the server stores the canonical JSON and a worker re-parses it).
#include <nlohmann/json.hpp>

#include "common/dem/run.hpp"  // to_run_config returns the engine's RunConfig
#include "common/spec/job_spec.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

using nlohmann::json;
using sj::fuzz::require;

void check_fixed_point(const sj::spec::JobSpec& s, sj::spec::ParseOptions opt) {
  const json canon = sj::spec::to_json(s);
  const std::string key = sj::spec::canonical_key(s);
  require(key.size() == 64, "canonical key is not a hex SHA-256");
  // Through text, as it travels: doubles must dump and parse back to the same bits.
  const json again_json = json::parse(canon.dump());
  auto again = sj::spec::parse_job_spec(again_json, opt);
  require(again.ok(), "canonical spec " + canon.dump() + " is refused: " +
                          (again.ok() ? std::string() : again.error().field + ": " +
                                                             again.error().message));
  require(sj::spec::to_json(again.value()) == canon,
          "canonical spec changes on a second parse: " + canon.dump() + " -> " +
              sj::spec::to_json(again.value()).dump());
  require(sj::spec::canonical_key(again.value()) == key, "canonical key changes on a second parse");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const json j = json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;
  for (bool any_N : {false, true}) {
    sj::spec::ParseOptions opt;
    opt.any_N = any_N;
    auto parsed = sj::spec::parse_job_spec(j, opt);
    if (!parsed.ok()) {
      // A refusal must say why; the field may be "" only for the body as a whole.
      require(!parsed.error().message.empty(), "error without a message");
      continue;
    }
    check_fixed_point(parsed.value(), opt);
    (void)sj::spec::to_run_config(parsed.value());
  }
  return 0;
}
