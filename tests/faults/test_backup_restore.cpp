// `shearjam-server --backup FILE` while the server runs and writes, and the restore of
// docs/reliability.md: the copy plus the results directory, started as a fresh data directory.
#include <gtest/gtest.h>

#include <atomic>

#include "tests/faults/fault_workers.hpp"

namespace sj::test {
namespace {

int backup(const std::string& data, const std::string& file, const std::string& log) {
  Process p({bin("server/shearjam-server"), "--data", data, "--backup", file}, log);
  return p.wait_exit(60);
}

TEST(Backup, AnOnlineBackupUnderWritesRestoresToAWorkingServer) {
  TempDir dir("backup");
  const std::string data = dir.path + "/data", copy = dir.path + "/copy.sqlite";
  const std::vector<std::string> opts = {"--lease-seconds", "60"};
  Server srv(data, opts);
  Api api = srv.api();
  std::vector<json> specs;
  for (int seed = 0; seed < 4; ++seed) specs.push_back(tiny_job(100 + seed, "backup"));
  ASSERT_EQ(api.post("/api/jobs", {{"jobs", specs}}).status, 201);
  std::map<int64_t, MadeResult> made;
  std::vector<AcceptedCompletion> accepted;
  auto finish_one = [&](Api& a, int port) {
    auto l = claim(a, "synthetic");
    ASSERT_TRUE(l);
    const int64_t seed = l->spec["seed"].get<int64_t>();
    if (!made.count(seed)) made[seed] = make_result(dir.path, l->spec, "r" + std::to_string(seed));
    const MadeResult& r = made[seed];
    ASSERT_EQ(put_result(port, *l, r.bytes), 204);
    ASSERT_EQ(complete(port, *l, r.summary).status, 200);
    accepted.push_back({l->id, l->lease});
  };
  finish_one(api, srv.port());
  finish_one(api, srv.port());

  // Submissions keep arriving while the copy is taken: the backup must not block or break them.
  std::atomic<bool> stop{false};
  std::atomic<int> refused{0};
  std::thread writer([&] {
    Api w = srv.api();
    for (int i = 0; !stop; ++i)
      if (w.post("/api/jobs", tiny_job(1000 + i, "load")).status != 201) ++refused;
  });
  const int rc = backup(data, copy, dir.path + "/backup.log");
  stop = true;
  writer.join();
  ASSERT_EQ(rc, 0) << slurp(dir.path + "/backup.log");
  EXPECT_EQ(refused, 0);
  ASSERT_TRUE(fs::exists(copy));
  EXPECT_FALSE(fs::exists(copy + ".tmp"));

  // Changes after the backup are not in it; the restore re-runs what was not done then.
  finish_one(api, srv.port());
  srv.process().kill(SIGTERM);
  ASSERT_EQ(srv.process().wait_exit(20), 0);

  // The restore: the copy as the database file, and the results directory copied after it.
  const std::string restored = dir.path + "/restored";
  fs::create_directories(restored);
  fs::copy_file(copy, restored + "/shearjam.sqlite");
  fs::copy(data + "/results", restored + "/results", fs::copy_options::recursive);
  std::vector<AcceptedCompletion> in_copy(accepted.begin(), accepted.begin() + 2);
  auto v = store_violations(restored, in_copy);
  EXPECT_TRUE(v.empty()) << describe(v);

  Server back(restored, opts);
  Api api2 = back.api();
  EXPECT_EQ(api2.get("/api/jobs?status=done&campaign=backup").j.value("total", 0), 2);
  // The job claimed and done after the backup is queued in the copy: it runs again.
  accepted = in_copy;
  while (api2.get("/api/jobs?status=queued&campaign=backup").j.value("total", 0) > 0) {
    finish_one(api2, back.port());
    if (HasFatalFailure()) return;
  }
  v = store_violations(restored, accepted, {.expect_no_temporaries = true});
  EXPECT_TRUE(v.empty()) << describe(v);
}

TEST(Backup, ErrorsNameWhatIsWrongAndLeaveNoPartialFile) {
  TempDir dir("backup-err");
  EXPECT_EQ(backup(dir.path + "/nothing-here", dir.path + "/b.sqlite", dir.path + "/a.log"), 1);
  EXPECT_NE(slurp(dir.path + "/a.log").find("no database at"), std::string::npos)
      << slurp(dir.path + "/a.log");
  EXPECT_FALSE(fs::exists(dir.path + "/nothing-here"));  // a typo must not create a database
  const std::string data = dir.path + "/data";
  { Server srv(data); }
  EXPECT_EQ(backup(data, dir.path + "/no/such/dir/b.sqlite", dir.path + "/b.log"), 1);
  EXPECT_NE(slurp(dir.path + "/b.log").find("backup"), std::string::npos) << slurp(dir.path + "/b.log");
  EXPECT_FALSE(fs::exists(dir.path + "/no/such/dir/b.sqlite.tmp"));
}

}  // namespace
}  // namespace sj::test
