// `shearjam fit POINTS.csv --model ...`: reads the points, fits, prints the result JSON of
// spec/interfaces.md on stdout. Exit 0 with a result (converged or not), 1 unreadable data, 2 usage.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <optional>
#include <utility>
#include <vector>
#include <string>

#include "common/fit/fit.hpp"
#include "common/fit/registry.hpp"
#include "common/spec/fit_json.hpp"
#include "common/util/log.hpp"
#include "worker/cli/cli.hpp"
#include "worker/commands.hpp"

namespace sj::worker {
namespace {

const char* kFitFooter =
    "POINTS.csv: header row with phi and any of "
    "gamma_dot,mu,N,S,S_err,P,P_err,jammed_fraction,samples,\n"
    "samples_effective,S_P_cov,seed (rows with a seed are the seeds of their phi,gamma_dot,mu,N).\n"
    "Prints the fit result JSON (docs/fitting.md). Exit status 0 with a result, 1 if the data "
    "cannot\nbe read, 2 on bad usage.";

// The --model list comes from the registry, so a new model shows up here by itself.
std::string models_text() {
  std::string lines = "models:\n";
  for (const fit::ModelInfo& m : fit::models()) lines += "  " + m.name + ": " + m.summary + "\n";
  return lines;
}

bool parse_number(const std::string& text, double& out) {
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0' && std::isfinite(out);
}

bool parse_range(const std::string& text, std::pair<double, double>& out) {
  const size_t comma = text.find(',');
  if (comma == std::string::npos) return false;
  return parse_number(text.substr(0, comma), out.first) &&
         parse_number(text.substr(comma + 1), out.second) && out.first <= out.second;
}

// FitOptions fields named as the flags the user typed.
std::string flag_of(const std::string& field) {
  if (field == "phi_J") return "--phi-j";
  if (field == "phi_J_err") return "--phi-j-err";
  if (field == "phi_range") return "--phi-range";
  if (field == "gamma_dot_range") return "--gamma-dot-range";
  if (field == "bootstrap") return "--bootstrap";
  if (field == "case") return "--case";
  if (field == "corrections") return "--corrections";
  if (field == "correction_omega") return "--omega";
  return field;
}

}  // namespace

int cmd_fit(int argc, char** argv) {
  CLI::App app("Fits points from a CSV (docs/fitting.md).\n" + models_text(), "shearjam fit");
  cli::configure(app);
  app.footer(kFitFooter);
  fit::FitOptions opt;
  std::vector<std::string> paths;
  std::string model_text, case_text;
  // Numbers are taken as text and checked below, so that each message says which flag and why.
  std::map<std::string, std::string> text;
  app.add_option("POINTS.csv", paths, "the points");
  app.add_option("--model", model_text, fit::model_names_text());
  app.add_option("--case", case_text, "scaling only: A fixes phi_J (needs --phi-j), B fits it (default A)");
  for (const auto& [flag, help] : std::vector<std::pair<std::string, std::string>>{
           {"--phi-j", "fixed phi_J (scaling case A; jammed_fraction: fit the rest)"},
           {"--phi-j-err", "error of the fixed phi_J, propagated into the other errors"},
           {"--phi-range", "LO,HI: use only points with LO <= phi <= HI"},
           {"--gamma-dot-range", "LO,HI: use only points with LO <= gamma_dot <= HI"},
           {"--bootstrap", "also N bootstrap resamples of the points (bootstrap_stderr)"},
           {"--bootstrap-seed", "seed of the resampling (default 1)"},
           {"--omega", "fix omega of --corrections (default: fitted)"}})
    app.add_option(flag, text[flag], help);
  app.add_flag("--corrections", opt.corrections,
               "scaling only: fit the leading correction to scaling, S, P times "
               "(1 + c (gamma_dot / max rate)^omega)");
  bool no_stability = false;
  app.add_flag("--no-stability", no_stability, "skip the window scan and the case-B chi2(phi_J) profile");
  if (auto code = cli::parse(app, argc, argv)) return *code;
  opt.stability = !no_stability;
  auto usage_error = [&](const std::string& what) { return cli::usage_error(app, what); };
  double x = 0;
  std::pair<double, double> r;
  for (const auto& [flag, target] : std::vector<std::pair<std::string, std::optional<double>*>>{
           {"--phi-j", &opt.phi_J}, {"--phi-j-err", &opt.phi_J_err}, {"--omega", &opt.correction_omega}}) {
    if (!app.count(flag)) continue;
    if (!parse_number(text[flag], x)) return usage_error(flag + ": '" + text[flag] + "' is not a number");
    *target = x;
  }
  for (const auto& [flag, target] : std::vector<std::pair<std::string, std::optional<std::pair<double, double>>*>>{
           {"--phi-range", &opt.phi_range}, {"--gamma-dot-range", &opt.gamma_dot_range}}) {
    if (!app.count(flag)) continue;
    if (!parse_range(text[flag], r))
      return usage_error(flag + ": '" + text[flag] + "' is not LO,HI with LO <= HI");
    *target = r;
  }
  for (const std::string flag : {"--bootstrap", "--bootstrap-seed"}) {
    if (!app.count(flag)) continue;
    const std::string& v = text[flag];
    if (!parse_number(v, x) || x < 0 || x != std::floor(x) || x > 4e9)
      return usage_error(flag + ": '" + v + "' is not a non-negative integer");
    if (flag == "--bootstrap") {
      opt.bootstrap = x > 100000 ? -1 : int(x);  // fit() rejects out-of-range counts
    } else {
      opt.bootstrap_seed = unsigned(x);
    }
  }
  if (paths.size() > 1) return usage_error("more than one POINTS.csv given ('" + paths[1] + "')");
  const std::string path = paths.empty() ? std::string() : paths[0];
  if (path.empty()) return usage_error("POINTS.csv is required");
  if (model_text.empty()) return usage_error("--model is required");
  const fit::ModelInfo* model = fit::find_model(model_text);
  if (!model) {
    return usage_error("--model: '" + model_text + "' is not " + fit::model_names_text());
  }
  opt.model = model->name;
  if (!case_text.empty()) {
    if (model->cases.empty()) return usage_error("--case does not apply to --model " + model->name);
    if (std::find(model->cases.begin(), model->cases.end(), case_text) == model->cases.end()) {
      return usage_error("--case: '" + case_text + "' is not A or B");
    }
    opt.scaling_case = case_text[0];
  }

  auto points = fit::read_points_csv(path);
  if (!points) {
    std::fprintf(stderr, "shearjam fit: %s: %s\n", path.c_str(), points.error().message.c_str());
    return 1;
  }
  auto result = fit::fit(points.value(), opt);
  if (!result) {
    const Error& e = result.error();
    if (e.field.rfind("points[", 0) == 0) {  // cannot happen after the CSV check; kept for safety
      std::fprintf(stderr, "shearjam fit: %s: %s\n", path.c_str(), e.to_string().c_str());
      return 1;
    }
    return usage_error(flag_of(e.field) + ": " + e.message);
  }
  std::cout << spec::to_json(result.value()).dump(2) << "\n";
  return 0;
}

}  // namespace sj::worker
