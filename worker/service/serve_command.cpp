// Placeholder until this subcommand is written (owned by its component).
#include <cstdio>

#include "worker/commands.hpp"

namespace sj::worker {
int cmd_serve(int, char**) {
  std::fputs("shearjam: this subcommand is not built yet\n", stderr);
  return 1;
}
}  // namespace sj::worker
