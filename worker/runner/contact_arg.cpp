// --contact parsing (contact_arg.hpp). Ranges mirror common/spec/job_spec.cpp's "contact" rules
// so a force evaluation accepts exactly the constants a job accepts.
#include "worker/runner/contact_arg.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace sj::worker {

Result<dem::ContactParams> parse_contact_arg(const std::string& text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return Error{"--contact", std::string("invalid JSON: ") + e.what()};
  }
  if (!j.is_object()) return Error{"--contact", "must be a JSON object"};
  dem::ContactParams p;
  struct Field {
    const char* key;
    double* dst;
    bool positive;  // k_n must be > 0; the others may be 0
  };
  const Field fields[] = {{"k_n", &p.k_n, true},
                          {"eta_n", &p.eta_n, false},
                          {"k_t", &p.k_t, false},
                          {"eta_t", &p.eta_t, false}};
  for (auto it = j.begin(); it != j.end(); ++it) {
    const Field* f = nullptr;
    for (const auto& c : fields)
      if (it.key() == c.key) f = &c;
    const std::string name = "--contact." + it.key();
    if (!f) return Error{name, "unknown field (allowed: k_n, eta_n, k_t, eta_t)"};
    if (!it->is_number()) return Error{name, "must be a number"};
    const double v = it->get<double>();
    const bool ok = std::isfinite(v) && (f->positive ? v > 0 : v >= 0) && v <= 1e6;
    if (!ok) return Error{name, std::string("must be in ") + (f->positive ? "(" : "[") + "0, 1e6]"};
    *f->dst = v;
  }
  return p;
}

}  // namespace sj::worker
