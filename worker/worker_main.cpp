// shearjam-worker: `run` and `forces` locally, or `--server URL` to work a server's queue.
#include <cstdio>
#include <cstring>
#include <string>

#include "worker/commands.hpp"

namespace {
const char* kUsage =
    "usage: shearjam-worker run JOB.json --out RESULT.h5 [--threads T] [--init CONFIG.h5]\n"
    "       shearjam-worker forces CONFIG.h5 --out OUT.h5 [--mu MU] [--gamma-dot G] [--contact JSON]\n"
    "       shearjam-worker --server URL [--token-file F] [--threads T] [--once]\n"
    "Runs sheared-disk DEM jobs (README.md). Each subcommand takes --help.\n";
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
  if (sub == "run") return sj::worker::cmd_run(argc - 1, argv + 1);
  if (sub == "forces") return sj::worker::cmd_forces(argc - 1, argv + 1);
  if (sub == "serve") return sj::worker::cmd_serve(argc - 1, argv + 1);
  if (sub.rfind("--", 0) == 0) return sj::worker::cmd_serve(argc, argv);  // shearjam-worker --server URL
  std::fprintf(stderr, "shearjam-worker: unknown subcommand '%s' (try --help)\n", sub.c_str());
  return 2;
}
