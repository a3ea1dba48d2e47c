// RunSummary -> JSON (run_summary_json.hpp).
#include "common/spec/run_summary_json.hpp"

namespace sj::spec {

nlohmann::ordered_json run_summary_json(const dem::RunSummary& s) {
  const bool qs = s.jammed_fraction.has_value();
  nlohmann::ordered_json j = {
      {"S", s.S.mean},       {"S_err", s.S.err},         {"P", s.P.mean},
      {"P_err", s.P.err},    {"S_kin", s.S_kin.mean},    {"P_kin", s.P_kin.mean},
      {"z", s.z.mean},       {"steps", s.steps},         {"wall_seconds", s.wall_seconds},
      {"errors_reliable", s.S.err_reliable && s.P.err_reliable},
      {"samples", qs ? s.jammed_samples : s.S.samples},
      {"jammed_samples", s.jammed_samples}};
  if (qs) j["jammed_fraction"] = *s.jammed_fraction;
  return j;
}

}  // namespace sj::spec
