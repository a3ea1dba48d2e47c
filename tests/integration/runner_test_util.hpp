// Helpers of the local-runner integration tests: run the real shearjam-worker binary with
// captured stdout/stderr/exit status, scratch directories, and job files.
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace sj::runner_test {

struct ProcResult {
  int status = -1;  // exit status, or -1 if it did not exit normally
  std::string out, err;
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// Single-quotes an argument for /bin/sh.
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

class Scratch {
 public:
  Scratch() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("sj_runner_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
            std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~Scratch() { std::filesystem::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  // Runs shearjam-worker with `args` (already quoted where needed).
  ProcResult worker(const std::string& args) const {
    const std::string bin = std::string(SJ_BINARY_DIR) + "/worker/shearjam-worker";
    const std::string out = file(".stdout"), err = file(".stderr");
    const std::string cmd = quote(bin) + " " + args + " >" + quote(out) + " 2>" + quote(err);
    int raw = std::system(cmd.c_str());
    ProcResult r;
    r.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
    r.out = read_text(out);
    r.err = read_text(err);
    return r;
  }

 private:
  std::filesystem::path dir_;
};

// A sheared 16-disk job that runs in well under a second.
inline std::string tiny_sllod_job(int seed = 1, const std::string& extra = "") {
  return R"({"phi": 0.85, "gamma_dot": 1e-3, "N": 16, "seed": )" + std::to_string(seed) +
         R"(, "strain_transient": 0.02, "strain_measure": 0.04, "series_blocks": 8)" + extra + "}";
}

}  // namespace sj::runner_test
