// The model table: one entry per model, each built by its own fit_*.cpp.
#include "common/fit/registry.hpp"

#include "common/fit/models.hpp"

namespace sj::fit {

bool PointFilter::accepts(std::string_view job_method, double job_mu) const {
  if (job_method != method) return false;
  switch (mu) {
    case MuFilter::kZero:
      return job_mu == 0;
    case MuFilter::kPositive:
      return job_mu > 0;
    case MuFilter::kAny:
      return true;
  }
  return false;  // not reached: every MuFilter is handled above
}

const char* mu_filter_name(MuFilter m) {
  switch (m) {
    case MuFilter::kZero:
      return "zero";
    case MuFilter::kPositive:
      return "positive";
    case MuFilter::kAny:
      return "any";
  }
  return "any";  // not reached: every MuFilter is handled above
}

const std::vector<ModelInfo>& models() {
  static const std::vector<ModelInfo> table = {
      detail::jammed_fraction_model(),
      detail::scaling_model(),
      detail::frictional_model(),
  };
  return table;
}

const ModelInfo* find_model(std::string_view name) {
  for (const ModelInfo& m : models()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

std::string model_names_text() {
  const auto& t = models();
  std::string out;
  for (size_t k = 0; k < t.size(); ++k) {
    out += (k == 0 ? "" : k + 1 == t.size() ? " or " : ", ") + t[k].name;
  }
  return out;
}

}  // namespace sj::fit
