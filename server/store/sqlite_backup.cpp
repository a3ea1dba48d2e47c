// sqlite3_backup from the live database into a temporary file, then an atomic, durable rename.
// One step copies every page under one read transaction: in WAL mode that snapshot does not
// block the server's writers (chunked steps would restart whenever the server commits).
#include "server/store/backup.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>

#include "server/store/store_error.hpp"

namespace sj::server {
namespace {

// Owns a connection; closes it on scope exit.
struct Conn {
  sqlite3* db = nullptr;
  ~Conn() { sqlite3_close_v2(db); }
};

void open(Conn& c, const std::string& path, int flags, const char* role) {
  if (sqlite3_open_v2(path.c_str(), &c.db, flags, nullptr) != SQLITE_OK) {
    throw StoreError(std::string("backup: cannot open the ") + role + " " + path + ": " +
                     (c.db ? sqlite3_errmsg(c.db) : "out of memory"));
  }
  sqlite3_busy_timeout(c.db, 5000);
}

void fsync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_RDONLY | O_DIRECTORY : O_RDWR) | O_CLOEXEC);
  if (fd < 0) throw StoreError("backup: cannot open " + path + ": " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw StoreError("backup: cannot fsync " + path + ": " + std::strerror(err));
}

void copy(sqlite3* src, sqlite3* dst, const std::string& file) {
  sqlite3_backup* b = sqlite3_backup_init(dst, "main", src, "main");
  if (!b) throw StoreError("backup: cannot start the copy to " + file + ": " + sqlite3_errmsg(dst));
  int rc = SQLITE_OK;
  for (;;) {
    rc = sqlite3_backup_step(b, -1);
    if (rc == SQLITE_DONE) break;
    if (rc == SQLITE_OK) continue;
    if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    break;
  }
  sqlite3_backup_finish(b);
  if (rc != SQLITE_DONE)
    throw StoreError("backup: copy to " + file + " failed: " + sqlite3_errstr(rc));
}

void quick_check(sqlite3* db, const std::string& file) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, "PRAGMA quick_check", -1, &st, nullptr) != SQLITE_OK)
    throw StoreError("backup: cannot check " + file + ": " + sqlite3_errmsg(db));
  std::string verdict;
  if (sqlite3_step(st) == SQLITE_ROW) {
    const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    verdict = t ? t : "";
  }
  sqlite3_finalize(st);
  if (verdict != "ok") throw StoreError("backup: the copy " + file + " fails quick_check: " + verdict);
}

}  // namespace

void backup_database(const std::string& db_path, const std::string& file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(db_path, ec))
    throw StoreError("backup: no database at " + db_path + " (is --data right?)");
  const std::string tmp = file + ".tmp";
  fs::remove(tmp, ec);
  try {
    {
      Conn src, dst;
      // Read-write without CREATE: a WAL database needs its -shm, and a typo must not make one.
      open(src, db_path, SQLITE_OPEN_READWRITE, "database");
      open(dst, tmp, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, "backup file");
      copy(src.db, dst.db, file);
      quick_check(dst.db, file);
    }
    fsync_path(tmp, false);
    fs::rename(tmp, file);
  } catch (const fs::filesystem_error& e) {
    fs::remove(tmp, ec);
    throw StoreError(std::string("backup: ") + e.what());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::path dir = fs::absolute(file).parent_path();
  fsync_path(dir.string(), true);
}

}  // namespace sj::server
