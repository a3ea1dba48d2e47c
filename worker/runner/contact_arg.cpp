// --contact parsing (contact_arg.hpp): the job spec's own "contact" rules, so a force evaluation
// accepts exactly the constants a job accepts.
#include "worker/runner/contact_arg.hpp"

#include <nlohmann/json.hpp>

#include "common/spec/job_spec.hpp"

namespace sj::worker {

Result<dem::ContactParams> parse_contact_arg(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return Error{"--contact", std::string("invalid JSON: ") + e.what()};
  }
  return spec::parse_contact_params(j, "--contact");
}

}  // namespace sj::worker
