// sj_bench_sync_cost [--dir DIR] [--reps N]: the cost of durability on the disk holding DIR.
// (1) one-row commits as the store makes them (BEGIN IMMEDIATE, UPDATE, COMMIT in WAL mode)
//     with synchronous=NORMAL and FULL, interleaved so both see the same disk state;
// (2) result/checkpoint files written as before (write, rename) and as BlobStore now does
//     (write, fsync, rename, fsync of the directory), for 64 KB and 1 MB bodies.
// Prints medians and p99 in ms and the FULL/NORMAL and fsync/plain ratios.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bench/common/machine_info.hpp"
#include "server/store/blob_store.hpp"
#include "server/store/sqlite.hpp"
#include "worker/cli/cli.hpp"

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double pct(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p * double(v.size())))];
}

void row(const char* what, const std::vector<double>& v) {
  std::printf("%-34s n %5zu  median %8.3f ms  p99 %8.3f ms\n", what, v.size(), pct(v, 0.5),
              pct(v, 0.99));
}

// The write path BlobStore had before this change: no fsync anywhere.
void write_plain(const std::string& path, const std::string& bytes) {
  {
    std::ofstream out(path + ".tmp", std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
  }
  fs::rename(path + ".tmp", path);
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "sj-bench-sync";
  int reps = 200;
  namespace cli = sj::worker::cli;
  CLI::App app("The cost of durability on the disk holding DIR.", "sj_bench_sync_cost");
  cli::configure(app);
  app.add_option("--dir", dir, "scratch directory (removed and re-created)")->capture_default_str();
  app.add_option("--reps", reps, "commits and writes per case (fewer than 10 count as 10)")
      ->capture_default_str();
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  reps = std::max(10, reps);
  sj::bench::print_machine(argc, argv);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::printf("directory: %s (file system of the data directory under test)\n\n",
              fs::absolute(dir).c_str());

  // (1) commits. Two connections to two files, so each keeps its own WAL and mode.
  // (1) commits: a connection as main had it (NORMAL), one as Db opens it now (FULL), and the
  // same FULL connection committing with Durability::kRelaxed (what heartbeats may use).
  std::vector<double> normal, full, relaxed;
  {
    using sj::server::Durability;
    sj::server::Db a(dir + "/normal.sqlite", 5000), b(dir + "/full.sqlite", 5000);
    a.exec("PRAGMA synchronous=NORMAL");
    for (auto* db : {&a, &b}) {
      db->exec("CREATE TABLE jobs (id INTEGER PRIMARY KEY, progress REAL, running TEXT, updated REAL)");
      db->exec("INSERT INTO jobs VALUES (1, 0, '{}', 0)");
    }
    const std::string running(300, 'r');  // about a heartbeat's running averages
    struct Case {
      sj::server::Db* db;
      Durability d;
      std::vector<double>* out;
    };
    for (int i = 0; i < reps; ++i) {
      for (const Case& c : {Case{&a, Durability::kFull, &normal}, Case{&b, Durability::kFull, &full},
                            Case{&b, Durability::kRelaxed, &relaxed}}) {
        const auto t0 = Clock::now();
        sj::server::Transaction tx(*c.db, c.d);
        sj::server::Statement st(*c.db,
                                 "UPDATE jobs SET progress = ?1, running = ?2, updated = ?1 WHERE id = 1");
        st.bind(1, double(i)).bind(2, running).run();
        tx.commit();
        c.out->push_back(ms_since(t0));
      }
    }
  }
  row("commit, synchronous=NORMAL (main)", normal);
  row("commit, synchronous=FULL (now)", full);
  row("commit, FULL db, kRelaxed commit", relaxed);
  std::printf("FULL / NORMAL median ratio: %.2f; kRelaxed / NORMAL: %.2f\n\n",
              pct(full, 0.5) / pct(normal, 0.5), pct(relaxed, 0.5) / pct(normal, 0.5));

  // (2) files.
  sj::server::BlobStore blobs(dir + "/blobs");
  fs::create_directories(dir + "/plain");
  for (size_t size : {size_t(64) << 10, size_t(1) << 20}) {
    const std::string bytes(size, 'h');
    std::vector<double> plain, synced;
    for (int i = 0; i < reps; ++i) {
      auto t0 = Clock::now();
      write_plain(dir + "/plain/job-1.h5", bytes);
      plain.push_back(ms_since(t0));
      t0 = Clock::now();
      blobs.put_checkpoint(1, bytes);
      synced.push_back(ms_since(t0));
    }
    char label[64];
    std::snprintf(label, sizeof label, "%zu KB file, write+rename", size >> 10);
    row(label, plain);
    std::snprintf(label, sizeof label, "%zu KB file, +fsync file and dir", size >> 10);
    row(label, synced);
    std::printf("fsync / plain median ratio: %.2f\n\n", pct(synced, 0.5) / pct(plain, 0.5));
  }
  fs::remove_all(dir);
  return 0;
}
