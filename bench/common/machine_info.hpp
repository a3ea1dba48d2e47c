// The header every C++ benchmark prints before its numbers: machine, CPU, date, command.
#pragma once
#include <sys/utsname.h>

#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>

namespace sj::bench {

inline void print_machine(int argc, char** argv) {
  utsname u{};
  uname(&u);
  std::string cpu = "unknown";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S %Z", std::localtime(&now));
  std::printf("machine: %s %s %s %s; CPU: %s\ndate: %s\ncommand:", u.sysname, u.nodename, u.release,
              u.machine, cpu.c_str(), date);
  for (int k = 0; k < argc; ++k) std::printf(" %s", argv[k]);
  std::printf("\n\n");
}

}  // namespace sj::bench
