// The files are readable by the standard HDF5 tools (hdf5-tools' h5dump, a dependency in
// scripts/install-deps.sh): attributes print as text and numbers, series columns by name.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>

#include "common/h5/h5_layout.hpp"
#include "tests/unit/h5/h5_test_util.hpp"

namespace sj::h5 {
namespace {

// Runs `h5dump ARGS` and returns its stdout; fails the test on a non-zero exit.
std::string h5dump(const std::string& args, const testing::ScratchDir& dir) {
  const std::string out = dir.file("dump.txt");
  const std::string cmd = "h5dump " + args + " >" + out + " 2>&1";
  int raw = std::system(cmd.c_str());
  EXPECT_TRUE(raw != -1 && WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << cmd << "\n"
                                                                    << testing::slurp(out);
  return testing::slurp(out);
}

TEST(H5Dump, ResultIsReadableByH5dump) {
  testing::ScratchDir dir;
  const std::string path = dir.file("r.h5");
  std::vector<dem::SeriesRow> rows(2);
  rows[0].S = 0.125;
  rows[1].S = 0.375;
  dem::RunSummary sm;
  sm.S = {0.25, 0.0625, 2, false};
  write_result(path, testing::five_disks(), rows, sm, R"({"phi":0.84,"N":5})", 0.5);

  std::string spec = h5dump("-a /result/job_spec " + path, dir);
  EXPECT_NE(spec.find(R"({"phi":0.84,"N":5})"), std::string::npos) << spec;
  EXPECT_NE(spec.find("H5T_STRING"), std::string::npos) << spec;

  std::string s = h5dump("-d /series/S " + path, dir);
  EXPECT_NE(s.find("0.125, 0.375"), std::string::npos) << s;

  std::string n = h5dump("-a /config/N " + path, dir);
  EXPECT_NE(n.find("H5T_STD_I64LE"), std::string::npos) << n;
  EXPECT_NE(n.find("(0): 5"), std::string::npos) << n;

  std::string pos = h5dump("-d /config/position " + path, dir);
  EXPECT_NE(pos.find("( 5, 2 )"), std::string::npos) << pos;
  EXPECT_NE(pos.find("(1,0): 1.1, 1.6"), std::string::npos) << pos;
}

}  // namespace
}  // namespace sj::h5
