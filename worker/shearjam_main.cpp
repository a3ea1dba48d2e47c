// shearjam: the user-facing CLI. `fit` fits points from a CSV; run/forces/serve are the worker's.
#include "worker/commands.hpp"
#include "worker/subcommands.hpp"

int main(int argc, char** argv) {
  using namespace sj::worker;
  return dispatch("shearjam", "shearjam's command line (README.md).",
                  {{"fit", "fit POINTS.csv --model ...: fit points from a CSV", cmd_fit},
                   {"run", "as shearjam-worker run", cmd_run},
                   {"forces", "as shearjam-worker forces", cmd_forces},
                   {"serve", "as shearjam-worker serve", cmd_serve}},
                  "", argc, argv);
}
