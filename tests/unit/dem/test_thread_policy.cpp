// The engine's thread choice: never more than asked, one thread for small systems.
#include "common/dem/thread_policy.hpp"

#include <gtest/gtest.h>

using namespace sj::dem;

TEST(ThreadPolicy, SmallSystemsRunOnOneThread) {
  EXPECT_EQ(threads_that_pay(1000, 2), 1);
  EXPECT_EQ(threads_that_pay(kMinDisksPerThread * 2 - 1, 2), 1);
  EXPECT_EQ(threads_that_pay(2, 16), 1);
}

TEST(ThreadPolicy, LargeSystemsGetWhatTheyAskForAndNoMore) {
  EXPECT_EQ(threads_that_pay(kMinDisksPerThread * 2, 2), 2);
  EXPECT_EQ(threads_that_pay(1000000, 2), 2);
  EXPECT_EQ(threads_that_pay(1000000, 1), 1);
  EXPECT_EQ(threads_that_pay(16000, 64), 8);
  EXPECT_EQ(threads_that_pay(16000, 0), 1);
}
