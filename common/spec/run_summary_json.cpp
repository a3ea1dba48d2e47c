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
      {"jammed_samples", s.jammed_samples},
      {"z_nr", s.z_nr.mean},
      {"S_P_cov", s.S_P_cov},
      {"strain_measured", s.strain_measured}};
  if (qs) {
    j["jammed_fraction"] = *s.jammed_fraction;
    j["jammed_samples_effective"] = s.jammed_samples_effective;
  }
  if (s.relaxation) {
    j["relax_steps_mean"] = s.relaxation->steps_mean;
    j["relax_steps_max"] = s.relaxation->steps_max;
    j["residual_force_max"] = s.relaxation->residual_max;
  }
  if (s.target_reached) j["target_reached"] = *s.target_reached;
  return j;
}

}  // namespace sj::spec
