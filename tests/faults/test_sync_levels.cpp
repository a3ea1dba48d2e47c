// The synchronous level of the store's connection: FULL by default, NORMAL only for the one
// commit of a Durability::kRelaxed transaction, FULL again afterwards (also after a rollback).
#include <gtest/gtest.h>

#include "server/store/sqlite.hpp"
#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

int64_t synchronous(server::Db& db) {
  server::Statement st(db, "PRAGMA synchronous");
  st.step();
  return st.int64(0);  // 1 NORMAL, 2 FULL
}

TEST(SyncLevels, FullUnlessOneTransactionAsksForRelaxed) {
  TempDir dir("sync");
  server::Db db(dir.path + "/s.sqlite", 1000);
  EXPECT_EQ(synchronous(db), 2);
  db.exec("CREATE TABLE t (x INTEGER)");
  {
    server::Transaction tx(db, server::Durability::kRelaxed);
    server::Statement st(db, "PRAGMA synchronous");
    st.step();
    EXPECT_EQ(st.int64(0), 1);
    server::Statement(db, "INSERT INTO t VALUES (1)").run();
    tx.commit();
  }
  EXPECT_EQ(synchronous(db), 2);
  {
    server::Transaction tx(db, server::Durability::kRelaxed);
    server::Statement(db, "INSERT INTO t VALUES (2)").run();
  }  // rolled back
  EXPECT_EQ(synchronous(db), 2);
  server::Statement count(db, "SELECT count(*) FROM t");
  count.step();
  EXPECT_EQ(count.int64(0), 1);
}

}  // namespace
}  // namespace sj::test
