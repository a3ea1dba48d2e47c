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
  // parse_job_spec insists on N % 4 == 0; for an --init run, validate N here and let the rest of
  // the spec go through the shared parser with a stand-in N.
  int64_t init_n = 0;
  if (for_init && j.is_object()) {
    auto it = j.find("N");
    const bool small_integer =
        it != j.end() && it->is_number_integer() &&
        (!it->is_number_unsigned() || it->get<uint64_t>() < (uint64_t(1) << 62));
    if (small_integer) {
      const int64_t n = it->get<int64_t>();
      if (n < 2)
        return file_error(path, Error{"N", "must be >= 2 (got " + std::to_string(n) + ")"});
      if (n % 4 != 0) {
        init_n = n;
        *it = 4 * (n / 4 + 1);
      }
    }
  }
  auto parsed = spec::parse_job_spec(j);
  if (!parsed) return file_error(path, parsed.error());
  spec::JobSpec s = std::move(parsed).value();
  if (init_n != 0) s.N = init_n;
  return s;
}

}  // namespace sj::worker
