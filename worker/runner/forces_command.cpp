// `shearjam-worker forces CONFIG.h5 --out OUT.h5 [--mu MU] [--gamma-dot G] [--contact JSON]`:
// contact forces, torques and virial stress of one configuration, no time step (validation
// against other codes). OUT.h5 holds the input /config and /forces (docs/hdf5.md).
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "common/dem/evaluate_forces.hpp"
#include "common/h5/h5_layout.hpp"
#include "worker/commands.hpp"
#include "worker/runner/args.hpp"
#include "worker/runner/contact_arg.hpp"

namespace sj::worker {
namespace {

const char* kForcesUsage =
    "usage: shearjam-worker forces CONFIG.h5 --out OUT.h5 [--mu MU] [--gamma-dot G] [--contact "
    "JSON]\n"
    "Evaluates contact forces, torques and the virial stress of CONFIG.h5's /config once.\n"
    "  --mu MU          friction coefficient (default 0)\n"
    "  --gamma-dot G    shear rate for the lab-frame relative velocities (default 0)\n"
    "  --contact JSON   e.g. '{\"k_n\":1,\"eta_n\":1,\"k_t\":1,\"eta_t\":1}' (defaults: "
    "spec/model.md)\n"
    "Writes OUT.h5 with /config (copied) and /forces; prints "
    "{\"S\":..,\"P\":..,\"z\":..,\"out\":..}.\n";

int usage_error(const Error& e) {
  std::fprintf(stderr, "shearjam-worker forces: %s (try --help)\n", e.to_string().c_str());
  return 2;
}

int failure(const std::string& msg) {
  std::fprintf(stderr, "shearjam-worker forces: %s\n", msg.c_str());
  return 1;
}

}  // namespace

int cmd_forces(int argc, char** argv) {
  auto parsed = parse_args(argc, argv, {"--out", "--mu", "--gamma-dot", "--contact"}, {"--help"});
  if (!parsed) return usage_error(parsed.error());
  const ParsedArgs& args = parsed.value();
  if (args.has("--help")) {
    std::fputs(kForcesUsage, stdout);
    return 0;
  }
  if (args.positional.size() != 1)
    return usage_error(Error{"", "expects exactly one CONFIG.h5, got " +
                                     std::to_string(args.positional.size()) + " arguments"});
  const auto out = args.value("--out");
  if (!out || out->empty()) return usage_error(Error{"--out", "is required"});

  dem::ContactParams params;
  if (auto c = args.value("--contact")) {
    auto p = parse_contact_arg(*c);
    if (!p) return usage_error(p.error());
    params = p.value();
  }
  if (auto m = args.value("--mu")) {
    auto v = parse_double_arg("--mu", *m);
    if (!v) return usage_error(v.error());
    if (v.value() < 0) return usage_error(Error{"--mu", "must be >= 0"});
    params.mu = v.value();
  }
  double gamma_dot = 0;
  if (auto g = args.value("--gamma-dot")) {
    auto v = parse_double_arg("--gamma-dot", *g);
    if (!v) return usage_error(v.error());
    gamma_dot = v.value();
  }

  try {
    const dem::SystemState state = h5::read_config(args.positional[0]);
    auto report = dem::evaluate_forces(state, params, gamma_dot);
    if (!report) return failure(report.error().to_string());
    h5::write_forces(*out, state, report.value());
    const auto& r = report.value();
    nlohmann::ordered_json j = {{"S", r.S}, {"P", r.P}, {"z", r.z}, {"out", *out}};
    std::printf("%s\n", j.dump().c_str());
  } catch (const h5::H5Error& e) {
    return failure(e.what());
  }
  return 0;
}

}  // namespace sj::worker
