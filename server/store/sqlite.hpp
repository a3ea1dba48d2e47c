// RAII wrappers over the SQLite C API: Db (a connection), Statement (prepared, bound by index),
// Transaction (BEGIN IMMEDIATE .. COMMIT, rolls back if not committed). Any non-OK code throws.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "server/store/store_error.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace sj::server {

class Db {
 public:
  // Opens (creating) the file, turns on WAL, foreign keys and a busy timeout.
  Db(const std::string& path, int busy_timeout_ms);
  ~Db();
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  void exec(const char* sql);  // for statements without parameters (pragmas, DDL)
  sqlite3* handle() { return db_; }
  int64_t changes() const;

 private:
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement(Db& db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Parameters are 1-based as in SQLite; nullopt binds NULL.
  Statement& bind(int i, int64_t v);
  Statement& bind(int i, double v);
  Statement& bind(int i, const std::string& v);
  Statement& bind(int i, std::string_view v);
  Statement& bind(int i, const char* v) { return bind(i, std::string_view(v)); }
  Statement& bind(int i, int v) { return bind(i, int64_t(v)); }
  Statement& bind_null(int i);
  template <typename T>
  Statement& bind(int i, const std::optional<T>& v) {
    return v ? bind(i, *v) : bind_null(i);
  }

  bool step();  // true while a row is available; false when done
  void run();   // step to completion, ignoring rows
  void reset();

  bool is_null(int col) const;
  int64_t int64(int col) const;
  double real(int col) const;
  std::string text(int col) const;
  std::optional<std::string> text_or_null(int col) const;
  std::optional<double> real_or_null(int col) const;

 private:
  Db& db_;
  sqlite3_stmt* st_ = nullptr;
};

// kFull (the connection's default, synchronous=FULL): COMMIT returns once the WAL is fsynced,
// for commits a reply promises (submit, claim, complete, fail, cancel). kRelaxed
// (synchronous=NORMAL for this one commit): survives a process crash, and a power cut loses it
// only until the next kFull commit, which fsyncs the WAL with it; for frequent, replaceable
// writes such as heartbeats. Cost of each: bench/durability, docs/reliability.md.
enum class Durability { kFull, kRelaxed };

// Writes go through BEGIN IMMEDIATE so that two writers serialise at the start, not at commit.
class Transaction {
 public:
  explicit Transaction(Db& db, Durability durability = Durability::kFull);
  ~Transaction();
  void commit();

 private:
  Db& db_;
  Durability durability_;
  bool done_ = false;
};

}  // namespace sj::server
