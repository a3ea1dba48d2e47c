// Provenance records (provenance.hpp). The only includer of the generated build_info.hpp in
// worker/, so a reconfigure that changes the git revision recompiles this file alone.
#include "worker/runner/provenance.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>

#include "common/util/build_info.hpp"

namespace sj::worker {

std::string iso_utc_now() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const std::time_t t = system_clock::to_time_t(now);
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, int(ms));
  return buf;
}

std::string host_name() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') return "unknown";
  return host;
}

h5::Provenance build_provenance() {
  h5::Provenance p;
  p.git_revision = build::kGitRevision;
  p.build_type = build::kBuildType;
  p.build_flags = build::kBuildFlags;
  p.compiler = build::kCompiler;
  p.host = host_name();
  return p;
}

nlohmann::ordered_json provenance_json(const h5::Provenance& p) {
  return {{"git_revision", p.git_revision}, {"build_type", p.build_type},
          {"build_flags", p.build_flags},   {"compiler", p.compiler},
          {"host", p.host},                 {"threads", p.threads},
          {"worker", p.worker},             {"started", p.started},
          {"finished", p.finished},         {"resumes", p.resumes}};
}

}  // namespace sj::worker
