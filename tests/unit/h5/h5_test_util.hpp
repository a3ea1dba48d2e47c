// Helpers of the HDF5 tests: a per-test scratch directory and small hand-built states.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "common/dem/state.hpp"

namespace sj::h5::testing {

// A fresh directory under the system temp dir, removed with the fixture.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("sj_h5_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// Five disks (not a multiple of 4: --init files may hold any N) with values that differ in every
// slot, so a swapped or shifted column cannot pass a round trip.
inline dem::SystemState five_disks() {
  dem::SystemState s;
  s.L = 4.25;
  s.strain = 1.375;
  s.time = 27.5;
  s.x = {0.0, 1.1, 2.2, 3.3, 4.2499999};
  s.y = {0.5, 1.6, 2.7, 3.8, 0.0};
  s.px = {1e-3, -2e-3, 3e-3, -4e-3, 5e-3};
  s.py = {-1e-4, 2e-4, -3e-4, 4e-4, -5e-4};
  s.omega = {0.01, -0.02, 0.03, -0.04, 0.05};
  s.diameter = {0.7, 0.8, 0.9, 1.0, 0.75};
  s.contacts = {{0, 1, 0.0125}, {1, 4, -0.003}, {2, 3, 1e-9}};
  return s;
}

inline void expect_same_state(const dem::SystemState& a, const dem::SystemState& b) {
  EXPECT_EQ(a.L, b.L);
  EXPECT_EQ(a.strain, b.strain);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.px, b.px);
  EXPECT_EQ(a.py, b.py);
  EXPECT_EQ(a.omega, b.omega);
  EXPECT_EQ(a.diameter, b.diameter);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (size_t k = 0; k < a.contacts.size(); ++k) {
    EXPECT_EQ(a.contacts[k].i, b.contacts[k].i) << "contact " << k;
    EXPECT_EQ(a.contacts[k].j, b.contacts[k].j) << "contact " << k;
    EXPECT_EQ(a.contacts[k].u_t, b.contacts[k].u_t) << "contact " << k;
  }
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace sj::h5::testing
