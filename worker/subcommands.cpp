// Subcommand dispatch with a CLI11-generated overview (subcommands.hpp).
#include "worker/subcommands.hpp"

#include <cstdio>

#include "common/util/memory_policy.hpp"
#include "worker/cli/cli.hpp"

namespace sj::worker {

int dispatch(const std::string& program, const std::string& description,
             const std::vector<Subcommand>& subs, const std::string& default_sub, int argc,
             char** argv) {
  // run, forces and serve run the engine, whose block starts and list rebuilds free and allocate
  // arrays of the system's size; the process keeps that memory instead of re-faulting it
  // (memory_policy.hpp; fit takes the same setting, to no effect). At 64000 disks: 1.03x a
  // 624-step job on one thread, 1.05x on two (bench/page_faults).
  util::retain_freed_memory();
  CLI::App app(description + "\nEach subcommand takes --help.", program);
  cli::configure(app);
  for (const Subcommand& s : subs) app.add_subcommand(s.name, s.summary);
  const std::string first = argc > 1 ? argv[1] : "";
  if (first == "--help" || first == "-h" || first == "help") {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  }
  for (const Subcommand& s : subs)
    if (s.name == first) return s.run(argc - 1, argv + 1);
  if (!default_sub.empty() && first.size() > 1 && first[0] == '-')
    for (const Subcommand& s : subs)
      if (s.name == default_sub) return s.run(argc, argv);
  if (first.empty()) {
    std::fputs(app.help().c_str(), stderr);
    return cli::kUsageExit;
  }
  return cli::usage_error(app, "unknown subcommand '" + first + "'");
}

}  // namespace sj::worker
