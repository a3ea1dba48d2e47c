// Reads the data directory the way a person checking it would: sqlite3 on the file (read-only;
// the server may still run, WAL lets both read) and the HDF5 result files.
#include "tests/faults/store_invariants.hpp"

#include <sqlite3.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "common/h5/h5_handle.hpp"
#include "common/spec/job_spec.hpp"

namespace sj::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Conn {
  sqlite3* db = nullptr;
  ~Conn() { sqlite3_close_v2(db); }
};

// Rows of a query without parameters, as strings (NULL -> "").
std::vector<std::vector<std::string>> rows(sqlite3* db, const char* sql) {
  std::vector<std::vector<std::string>> out;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &st, nullptr) != SQLITE_OK)
    throw std::runtime_error(std::string("cannot prepare ") + sql + ": " + sqlite3_errmsg(db));
  while (sqlite3_step(st) == SQLITE_ROW) {
    std::vector<std::string> r;
    for (int c = 0; c < sqlite3_column_count(st); ++c) {
      const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(st, c));
      r.emplace_back(t ? t : "");
    }
    out.push_back(std::move(r));
  }
  sqlite3_finalize(st);
  return out;
}

bool same(double a, double b) { return a == b || std::abs(a - b) <= 1e-12 * std::abs(a); }

// The file's /result against the row: the numbers the worker sent and the spec it ran.
void check_result_file(const std::string& path, int64_t id, const std::string& key,
                       const json& summary, std::vector<std::string>& v) {
  const std::string job = "job " + std::to_string(id) + ": ";
  try {
    h5::File f = h5::File::open_read(path);
    h5::Group r = f.open_group("result");
    for (const char* k : {"S", "P", "S_kin", "P_kin", "z"}) {
      if (!summary.contains(k) || !summary[k].is_number()) {
        v.push_back(job + "row summary lacks " + k);
        continue;
      }
      if (!same(r.attr_f64(k), summary[k].get<double>()))
        v.push_back(job + "/result " + k + " = " + std::to_string(r.attr_f64(k)) + " but its row says " +
                    summary[k].dump());
    }
    if (summary.contains("steps") && r.attr_i64("steps") != summary["steps"].get<int64_t>())
      v.push_back(job + "/result steps differ from its row");
    auto spec = spec::parse_job_spec(json::parse(r.attr_string("job_spec"), nullptr, false));
    if (!spec)
      v.push_back(job + "/result job_spec does not parse: " + spec.error().to_string());
    else if (spec::canonical_key(spec.value()) != key)
      v.push_back(job + "the result file is of another spec than its row");
  } catch (const std::exception& e) {
    v.push_back(job + "result file " + path + " unreadable: " + e.what());
  }
}

}  // namespace

std::vector<std::string> store_violations(const std::string& data_dir,
                                          const std::vector<AcceptedCompletion>& accepted,
                                          InvariantOptions options) {
  std::vector<std::string> v;
  const std::string db_path = data_dir + "/shearjam.sqlite";
  Conn c;
  if (sqlite3_open_v2(db_path.c_str(), &c.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    v.push_back("cannot open " + db_path);
    return v;
  }
  sqlite3_busy_timeout(c.db, 10000);
  std::vector<std::vector<std::string>> integrity;
  try {
    integrity = rows(c.db, "PRAGMA integrity_check");
  } catch (const std::runtime_error&) {
    // A WAL database on a read-only mount without its -shm opens only as immutable (nothing
    // can be writing it then).
    sqlite3_close_v2(c.db);
    c.db = nullptr;
    const std::string uri = "file:" + db_path + "?immutable=1";
    if (sqlite3_open_v2(uri.c_str(), &c.db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) !=
        SQLITE_OK) {
      v.push_back("cannot open " + db_path + " even as immutable");
      return v;
    }
    integrity = rows(c.db, "PRAGMA integrity_check");
  }
  if (integrity.size() != 1 || integrity[0][0] != "ok") {
    for (const auto& r : integrity) v.push_back("integrity_check: " + r[0]);
  }
  for (const auto& r : rows(c.db, "SELECT key, count(*) FROM jobs GROUP BY key HAVING count(*) > 1"))
    v.push_back("spec key " + r[0] + " stored " + r[1] + " times");

  std::set<int64_t> done;
  for (const auto& r :
       rows(c.db, "SELECT id, key, summary, finished IS NOT NULL FROM jobs WHERE status = 'done'")) {
    const int64_t id = std::stoll(r[0]);
    done.insert(id);
    if (r[3] != "1") v.push_back("job " + r[0] + ": done without a finish time");
    json summary = json::parse(r[2], nullptr, false);
    if (!summary.is_object()) {
      v.push_back("job " + r[0] + ": done without a summary");
      continue;
    }
    const std::string file = data_dir + "/results/job-" + r[0] + ".h5";
    if (!fs::exists(file)) {
      v.push_back("job " + r[0] + ": done but " + file + " is missing");
      continue;
    }
    check_result_file(file, id, r[1], summary, v);
  }
  for (const auto& r : rows(c.db, "SELECT id FROM jobs WHERE status = 'running' AND lease_token IS NULL"))
    v.push_back("job " + r[0] + ": running without a lease");

  std::map<int64_t, std::set<std::string>> leases;
  for (const auto& a : accepted) leases[a.job].insert(a.lease);
  for (const auto& [job, ls] : leases) {
    if (ls.size() > 1)
      v.push_back("job " + std::to_string(job) + " done twice (" + std::to_string(ls.size()) +
                  " leases had complete accepted)");
    if (!done.count(job))
      v.push_back("job " + std::to_string(job) + ": complete was accepted but the job is not done");
  }
  if (options.expect_no_temporaries) {
    for (const char* sub : {"results", "checkpoints"}) {
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(data_dir + "/" + sub, ec))
        if (e.path().extension() == ".tmp") v.push_back("stray temporary " + e.path().string());
    }
  }
  return v;
}

std::string describe(const std::vector<std::string>& violations) {
  std::string s;
  for (const auto& x : violations) s += "  " + x + "\n";
  return s.empty() ? "no violations" : s;
}

}  // namespace sj::test
