// Online backup of the server's SQLite file: a consistent copy taken while the server runs
// (SQLite's backup API, in sqlite_backup.cpp), for `shearjam-server --backup FILE`. Restore:
// docs/reliability.md.
#pragma once
#include <string>

namespace sj::server {

// Copies the database at db_path (which must exist) to `file`: written as FILE.tmp, checked
// with PRAGMA quick_check, fsynced, then renamed over `file`, so `file` is always either the old
// copy or a complete new one. Throws StoreError naming what failed.
void backup_database(const std::string& db_path, const std::string& file);

}  // namespace sj::server
