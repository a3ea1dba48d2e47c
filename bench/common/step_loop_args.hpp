// The positional arguments the step-loop benchmarks share: a prepared state, the shear rate, the
// steps to time and the thread count (bench/engine_throughput, bench/friction_throughput).
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "bench/common/whole_number.hpp"
#include "worker/cli/cli.hpp"

namespace sj::bench {

struct StepLoopArgs {
  std::string data_file;
  double gamma_dot = 0;
  long steps = 0;
  int threads = 1;
};

inline void add_step_loop_args(CLI::App& app, StepLoopArgs& a) {
  namespace cli = sj::worker::cli;
  app.add_option("DATA_FILE", a.data_file, "LAMMPS data file of the prepared state")->required();
  app.add_option("GAMMA_DOT", a.gamma_dot, "shear rate")->required()->check(cli::finite_number());
  app.add_option("STEPS", a.steps, "steps to time")->required()->check(whole_number_at_least(0));
  app.add_option("THREADS", a.threads, "OpenMP threads")
      ->required()
      ->check(whole_number_at_least(1));
}

}  // namespace sj::bench
