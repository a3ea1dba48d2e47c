// The subcommand table of shearjam-worker and shearjam: one row per subcommand, so that dispatch
// and the generated top-level --help cannot disagree.
#pragma once
#include <string>
#include <vector>

namespace sj::worker {

struct Subcommand {
  std::string name, summary;
  int (*run)(int argc, char** argv);  // argv[0] is the subcommand's name
};

// Dispatches argv[1] to its subcommand (`program --help` lists them). When `default_sub` is not
// empty, a first argument that is an option (other than --help) goes to that subcommand.
int dispatch(const std::string& program, const std::string& description,
             const std::vector<Subcommand>& subs, const std::string& default_sub, int argc,
             char** argv);

}  // namespace sj::worker
