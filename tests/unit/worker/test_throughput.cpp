// Throughput: the assumed rate until something was measured, then total work over total time.
#include <gtest/gtest.h>

#include "worker/service/throughput.hpp"

namespace sj::worker {
namespace {

TEST(Throughput, AssumedUntilMeasuredThenPooled) {
  Throughput t(1e6);
  EXPECT_FALSE(t.measured());
  EXPECT_EQ(t.rate(), 1e6);
  t.add(0, 5);      // nothing computed: no information
  t.add(1e9, 0);    // no time: no information
  EXPECT_FALSE(t.measured());
  t.add(4e7, 2);
  t.add(2e7, 4);
  EXPECT_TRUE(t.measured());
  EXPECT_DOUBLE_EQ(t.rate(), 6e7 / 6);
}

}  // namespace
}  // namespace sj::worker
