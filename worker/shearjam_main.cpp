// shearjam: the user-facing CLI. `fit` fits points from a CSV; run/forces/serve pass through to
// the worker's subcommands.
#include <cstdio>
#include <string>

#include "worker/commands.hpp"

namespace {
const char* kUsage =
    "usage: shearjam fit POINTS.csv --model jammed_fraction|scaling|frictional [--case A|B]\n"
    "                    [--phi-j X] [--phi-range LO,HI] [--gamma-dot-range LO,HI] [--bootstrap N]\n"
    "       shearjam run|forces|serve ...   (as shearjam-worker)\n";
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string sub = argv[1];
  if (sub == "--help" || sub == "-h" || sub == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (sub == "fit") return sj::worker::cmd_fit(argc - 1, argv + 1);
  if (sub == "run") return sj::worker::cmd_run(argc - 1, argv + 1);
  if (sub == "forces") return sj::worker::cmd_forces(argc - 1, argv + 1);
  if (sub == "serve") return sj::worker::cmd_serve(argc - 1, argv + 1);
  std::fprintf(stderr, "shearjam: unknown subcommand '%s' (try --help)\n", sub.c_str());
  return 2;
}
