// The checks every fault test ends with (issue 12 item 3): the SQLite file passes
// PRAGMA integrity_check, every done job has its result file and that file's /result matches
// its row, and no job was done twice.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace sj::test {

// A complete the server accepted (2xx), as seen by the caller (the phase proxy's records or the
// test's own synthetic calls). The same lease accepted twice is one completion (a retry).
struct AcceptedCompletion {
  int64_t job = 0;
  std::string lease;
};

struct InvariantOptions {
  // After a restart the server has removed temporaries: none may remain then.
  bool expect_no_temporaries = false;
};

// Empty when everything holds; otherwise one line per violation, naming the job.
std::vector<std::string> store_violations(const std::string& data_dir,
                                          const std::vector<AcceptedCompletion>& accepted = {},
                                          InvariantOptions options = {});

// The violations as one message for a gtest assertion.
std::string describe(const std::vector<std::string>& violations);

}  // namespace sj::test
