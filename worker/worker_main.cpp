// shearjam-worker: `run` and `forces` locally, or `--server URL` (`serve`) to work a server's queue.
#include "worker/commands.hpp"
#include "worker/subcommands.hpp"

int main(int argc, char** argv) {
  using namespace sj::worker;
  return dispatch("shearjam-worker", "Runs sheared-disk DEM jobs (README.md).",
                  {{"run", "run JOB.json --out RESULT.h5: one job here", cmd_run},
                   {"forces", "forces CONFIG.h5 --out OUT.h5: contact forces of one configuration",
                    cmd_forces},
                   {"serve", "[serve] --server URL: claim and run a server's jobs", cmd_serve}},
                  "serve", argc, argv);
}
