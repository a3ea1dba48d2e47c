// JOB.json reader of the local runner (job_file.hpp).
#include "worker/runner/job_file.hpp"

#include <fstream>
#include <sstream>

namespace sj::worker {
namespace {

Error file_error(const std::string& path, const Error& e) {
  return Error{e.field,
               path + ": " + (e.field.empty() ? "" : "field " + e.field + ": ") + e.message};
}

}  // namespace

Result<spec::JobSpec> read_job_file(const std::string& path, bool for_init) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"", path + ": cannot read the job file"};
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    return Error{"", path + ": invalid JSON: " + e.what()};
  }
  auto parsed = spec::parse_job_spec(j, spec::ParseOptions{.any_N = for_init});
  if (!parsed) return file_error(path, parsed.error());
  return std::move(parsed).value();
}

}  // namespace sj::worker
