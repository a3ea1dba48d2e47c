// `shearjam-worker forces CONFIG.h5 --out OUT.h5 [--mu MU] [--gamma-dot G] [--contact JSON]`:
// contact forces, torques and virial stress of one configuration, no time step (validation
// against other codes). OUT.h5 holds the input /config and /forces (docs/hdf5.md).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/dem/evaluate_forces.hpp"
#include "common/h5/h5_layout.hpp"
#include "common/h5/isolated_read.hpp"
#include "common/util/log.hpp"
#include "worker/cli/cli.hpp"
#include "worker/commands.hpp"
#include "worker/runner/contact_arg.hpp"

namespace sj::worker {
namespace {

int failure(const std::string& msg) {
  spdlog::error("{}", msg);
  return 1;
}

}  // namespace

int cmd_forces(int argc, char** argv) {
  CLI::App app("Evaluates contact forces, torques and the virial stress of CONFIG.h5's /config "
               "once.\nWrites OUT.h5 with /config (copied) and /forces; prints "
               "{\"S\":..,\"P\":..,\"z\":..,\"out\":..}.",
               "shearjam-worker forces");
  cli::configure(app);
  std::vector<std::string> configs;
  std::string out, contact;
  double mu = 0, gamma_dot = 0;
  app.add_option("CONFIG.h5", configs, "a shearjam HDF5 file with /config");
  app.add_option("--out", out, "output file")->type_name("FILE");
  app.add_option("--mu", mu, "friction coefficient")
      ->type_name("MU")
      ->check(cli::finite_number())
      ->check(CLI::Range(0.0, 1e300))
      ->capture_default_str();
  app.add_option("--gamma-dot", gamma_dot, "shear rate for the lab-frame relative velocities")
      ->type_name("G")
      ->check(cli::finite_number())
      ->capture_default_str();
  app.add_option("--contact", contact,
                 "e.g. '{\"k_n\":1,\"eta_n\":1,\"k_t\":1,\"eta_t\":1}' (defaults: docs/model.md)")
      ->type_name("JSON");
  if (auto code = cli::parse(app, argc, argv)) return *code;
  if (configs.size() != 1)
    return cli::usage_error(app, "expects exactly one CONFIG.h5, got " +
                                     std::to_string(configs.size()) + " arguments");
  if (out.empty()) return cli::usage_error(app, "--out: is required");

  dem::ContactParams params;
  if (app.count("--contact")) {
    auto p = parse_contact_arg(contact);
    if (!p) return cli::usage_error(app, p.error().to_string());
    params = p.value();
  }
  if (app.count("--mu")) params.mu = mu;
  sj::log::init("shearjam-worker");

  try {
    const dem::SystemState state = h5::read_config_isolated(configs[0]);
    auto report = dem::evaluate_forces(state, params, gamma_dot);
    if (!report) return failure(report.error().to_string());
    h5::write_forces(out, state, report.value());
    const auto& r = report.value();
    nlohmann::ordered_json j = {{"S", r.S}, {"P", r.P}, {"z", r.z}, {"out", out}};
    std::printf("%s\n", j.dump().c_str());
  } catch (const h5::H5Error& e) {
    return failure(e.what());
  }
  return 0;
}

}  // namespace sj::worker
