// The output of a shell command, without its trailing newlines (benchmark headers: uname, the
// CPU model, the load, the date).
#pragma once
#include <cstdio>
#include <string>

namespace sj::bench {

inline std::string shell_output(const char* cmd) {
  std::string out;
  if (FILE* p = popen(cmd, "r")) {
    char buf[512];
    while (fgets(buf, sizeof buf, p)) out += buf;
    pclose(p);
  }
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

}  // namespace sj::bench
