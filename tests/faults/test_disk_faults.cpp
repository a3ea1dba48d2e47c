// A full and a read-only data directory, on a small tmpfs mounted for the test (needs root and
// mount(2); skipped with the reason otherwise). Each ends in a clear error, nothing corrupted,
// and recovery once space or write access returns.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <cerrno>
#include <cstring>

#include "tests/faults/fault_workers.hpp"

namespace sj::test {
namespace {

// A tmpfs of `megabytes` at `path`, unmounted at destruction.
class SmallFs {
 public:
  SmallFs(std::string path, int megabytes) : path_(std::move(path)) {
    fs::create_directories(path_);
    const std::string opt = "size=" + std::to_string(megabytes) + "m";
    if (::mount("tmpfs", path_.c_str(), "tmpfs", 0, opt.c_str()) != 0) {
      error_ = std::string("mount tmpfs: ") + std::strerror(errno);
      return;
    }
    mounted_ = true;
  }
  ~SmallFs() {
    if (mounted_) ::umount2(path_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  const std::string& error() const { return error_; }
  bool set_read_only(bool ro) {
    const unsigned long flags = MS_REMOUNT | (ro ? MS_RDONLY : 0);
    return ::mount("tmpfs", path_.c_str(), "tmpfs", flags, nullptr) == 0;
  }
  // Writes a filler file until the file system says ENOSPC.
  void fill(const std::string& name) {
    FILE* f = std::fopen((path_ + "/" + name).c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::string chunk(64 * 1024, 'x');
    while (std::fwrite(chunk.data(), 1, chunk.size(), f) == chunk.size()) {
    }
    std::fclose(f);
    // The last partial chunk: byte by byte until the final page is full.
    f = std::fopen((path_ + "/" + name).c_str(), "ab");
    while (std::fputc('x', f) != EOF && std::fflush(f) == 0) {
    }
    std::fclose(f);
  }

 private:
  std::string path_, error_;
  bool mounted_ = false;
};

bool mentions(const Reply& r, const std::vector<std::string>& words) {
  for (const auto& w : words)
    if (r.body.find(w) != std::string::npos) return true;
  return false;
}

TEST(DiskFaults, AFullDataDirectoryGivesAClearErrorLosesNothingAndRecovers) {
  TempDir dir("diskfull");
  const std::string data = dir.path + "/data";
  SmallFs small(data, 8);
  if (!small.mounted()) GTEST_SKIP() << "cannot mount a small file system here: " << small.error();
  const std::vector<std::string> opts = {"--lease-seconds", "60"};
  Server srv(data, opts);
  Api api = srv.api();
  const json a = tiny_job(11, "full"), b = tiny_job(12, "full");
  ASSERT_EQ(api.post("/api/jobs", {{"jobs", {a, b}}}).status, 201);
  MadeResult ra = make_result(dir.path, a, "ra"), rb = make_result(dir.path, b, "rb");
  auto la = claim(api, "synthetic");
  auto lb = claim(api, "synthetic");
  ASSERT_TRUE(la && lb);
  if (la->spec["seed"] != 11) std::swap(la, lb);
  std::vector<AcceptedCompletion> accepted;

  // Job b's result is staged while there is room; then the disk fills.
  ASSERT_EQ(put_result(srv.port(), *lb, rb.bytes), 204);
  small.fill("filler");

  // An upload fails with a reason a person can act on, and the server keeps serving reads.
  httplib::Client cli("127.0.0.1", srv.port());
  auto up = cli.Put("/api/worker/jobs/" + std::to_string(la->id) + "/result",
                    {{"X-Lease", la->lease}}, ra.bytes, "application/x-hdf5");
  ASSERT_TRUE(up);
  EXPECT_GE(up->status, 500) << up->body;
  EXPECT_NE(up->body.find("No space left on device"), std::string::npos) << up->body;
  EXPECT_EQ(api.get("/api/jobs").status, 200);
  // A commit that needs new pages (a long series) cannot be written either.
  json series = json::array();
  for (int i = 0; i < 4000; ++i) series.push_back({{"strain", i * 1e-3}, {"S", 1e-4}, {"pad", std::string(200, 'p')}});
  auto big = cli.Post("/api/worker/jobs/" + std::to_string(lb->id) + "/complete", {{"X-Lease", lb->lease}},
                      json{{"summary", rb.summary}, {"series", series}}.dump(), "application/json");
  ASSERT_TRUE(big);
  const bool b_done_while_full = big->status == 200;
  if (!b_done_while_full) {
    Reply r{big->status, big->body, json::parse(big->body, nullptr, false)};
    EXPECT_TRUE(mentions(r, {"full", "No space"})) << big->body;
  } else {
    accepted.push_back({lb->id, lb->lease});
  }
  auto v = store_violations(data);
  EXPECT_TRUE(v.empty()) << "while full:\n" << describe(v);

  // Space returns: the same calls now succeed.
  fs::remove(data + "/filler");
  ASSERT_EQ(put_result(srv.port(), *la, ra.bytes), 204);
  Reply da = complete(srv.port(), *la, ra.summary);
  ASSERT_EQ(da.status, 200) << da.body;
  accepted.push_back({la->id, la->lease});
  if (!b_done_while_full) {
    // Needs the idempotent complete (issue 12 item 2) when the failed commit had already
    // moved the staged file into place: the retry must still answer 200.
    Reply db = complete(srv.port(), *lb, rb.summary);
    EXPECT_EQ(db.status, 200) << db.body;
    if (db.status == 200) accepted.push_back({lb->id, lb->lease});
  }
  crash_and_restart(srv, opts);
  v = store_violations(data, accepted, {.expect_no_temporaries = true});
  EXPECT_TRUE(v.empty()) << "after recovery:\n" << describe(v);
  EXPECT_TRUE(job_done(api, la->id));
}

TEST(DiskFaults, AReadOnlyDataDirectoryStopsTheServerWithAClearErrorAndNothingIsLost) {
  TempDir dir("diskro");
  const std::string data = dir.path + "/data";
  SmallFs small(data, 16);
  if (!small.mounted()) GTEST_SKIP() << "cannot mount a small file system here: " << small.error();
  const std::vector<std::string> opts = {"--lease-seconds", "60"};
  std::vector<AcceptedCompletion> accepted;
  const json a = tiny_job(21, "ro"), b = tiny_job(22, "ro");
  MadeResult ra = make_result(dir.path, a, "ra"), rb = make_result(dir.path, b, "rb");
  {
    Server srv(data, opts);
    Api api = srv.api();
    ASSERT_EQ(api.post("/api/jobs", {{"jobs", {a, b}}}).status, 201);
    auto l = claim(api, "synthetic");
    ASSERT_TRUE(l);
    const MadeResult& r = l->spec["seed"] == 21 ? ra : rb;
    ASSERT_EQ(put_result(srv.port(), *l, r.bytes), 204);
    ASSERT_EQ(complete(srv.port(), *l, r.summary).status, 200);
    accepted.push_back({l->id, l->lease});
    srv.process().kill(SIGTERM);
    ASSERT_EQ(srv.process().wait_exit(20), 0);
  }
  // Written outside the mount so the server can still report its port and log.
  ASSERT_TRUE(small.set_read_only(true)) << std::strerror(errno);
  Process ro({bin("server/shearjam-server"), "--port", "0", "--data", data}, dir.path + "/ro.log");
  EXPECT_EQ(ro.wait_exit(30), 1) << ro.log();
  const std::string log = ro.log();
  EXPECT_NE(log.find(data), std::string::npos) << "the error should name the directory: " << log;
  EXPECT_TRUE(log.find("read-only") != std::string::npos || log.find("readonly") != std::string::npos ||
              log.find("Read-only") != std::string::npos)
      << log;
  auto v = store_violations(data, accepted);
  EXPECT_TRUE(v.empty()) << "read-only:\n" << describe(v);

  ASSERT_TRUE(small.set_read_only(false)) << std::strerror(errno);
  Server srv(data, opts);
  Api api = srv.api();
  auto l = claim(api, "synthetic");
  ASSERT_TRUE(l);
  const MadeResult& r = l->spec["seed"] == 21 ? ra : rb;
  ASSERT_EQ(put_result(srv.port(), *l, r.bytes), 204);
  ASSERT_EQ(complete(srv.port(), *l, r.summary).status, 200);
  accepted.push_back({l->id, l->lease});
  EXPECT_EQ(api.get("/api/jobs?status=done").j.value("total", 0), 2);
  v = store_violations(data, accepted, {.expect_no_temporaries = true});
  EXPECT_TRUE(v.empty()) << "after recovery:\n" << describe(v);
}

}  // namespace
}  // namespace sj::test
