// The --contact JSON of `shearjam-worker forces`: {"k_n":..,"eta_n":..,"k_t":..,"eta_t":..},
// each optional (paper defaults), same ranges as the job spec's "contact" field.
#pragma once
#include <string>

#include "common/dem/contact_params.hpp"
#include "common/util/result.hpp"

namespace sj::worker {

// Unknown keys, non-numbers and out-of-range values give an Error naming "--contact.KEY".
Result<dem::ContactParams> parse_contact_arg(const std::string& json_text);

}  // namespace sj::worker
