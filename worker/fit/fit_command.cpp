// `shearjam fit POINTS.csv --model ...`: reads the points, fits, prints the result JSON of
// spec/interfaces.md on stdout. Exit 0 with a result (converged or not), 1 unreadable data, 2 usage.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "common/fit/fit.hpp"
#include "common/fit/registry.hpp"
#include "common/spec/fit_json.hpp"
#include "worker/commands.hpp"

namespace sj::worker {
namespace {

const char* kFitOptions =
    "  --case A|B              scaling only: A fixes phi_J (needs --phi-j), B fits it (default A)\n"
    "  --phi-j X               fixed phi_J (scaling case A; jammed_fraction: fit the rest)\n"
    "  --phi-j-err E           error of the fixed phi_J, propagated into the other errors\n"
    "  --phi-range LO,HI       use only points with LO <= phi <= HI\n"
    "  --gamma-dot-range LO,HI use only points with LO <= gamma_dot <= HI\n"
    "  --bootstrap N           also N bootstrap resamples of the points (bootstrap_stderr)\n"
    "  --bootstrap-seed S      seed of the resampling (default 1)\n"
    "  --corrections           scaling only: fit the leading correction to scaling,\n"
    "                          S, P times (1 + c (gamma_dot / max rate)^omega)\n"
    "  --omega W               fix omega of --corrections (default: fitted)\n"
    "  --no-stability          skip the window scan and the case-B chi2(phi_J) profile\n"
    "POINTS.csv: header row with phi and any of "
    "gamma_dot,mu,N,S,S_err,P,P_err,jammed_fraction,samples,\n"
    "samples_effective,S_P_cov,seed (rows with a seed are the seeds of their phi,gamma_dot,mu,N).\n"
    "Prints the fit result JSON (docs/fitting.md). Exit status 0 with a result, 1 if the data "
    "cannot\n"
    "be read, 2 on bad usage.\n";

// The --model list comes from the registry, so a new model shows up here by itself.
std::string usage_text() {
  std::string names, lines;
  for (const fit::ModelInfo& m : fit::models()) {
    names += (names.empty() ? "" : "|") + m.name;
    lines += "  " + m.name + ": " + m.summary + "\n";
  }
  return "usage: shearjam fit POINTS.csv --model " + names + " [options]\n" + lines + kFitOptions;
}

int usage_error(const std::string& what) {
  std::fprintf(stderr, "shearjam fit: %s (try --help)\n", what.c_str());
  return 2;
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
  std::string path, model_text, case_text;
  fit::FitOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(usage_text().c_str(), stdout);
      return 0;
    }
    if (a == "--corrections") {
      opt.corrections = true;
      continue;
    }
    if (a == "--no-stability") {
      opt.stability = false;
      continue;
    }
    if (a.rfind("--", 0) == 0) {
      if (i + 1 >= argc) return usage_error(a + " needs a value");
      const std::string v = argv[++i];
      double x = 0;
      std::pair<double, double> r;
      if (a == "--model") {
        model_text = v;
      } else if (a == "--case") {
        case_text = v;
      } else if (a == "--phi-j") {
        if (!parse_number(v, x)) return usage_error("--phi-j: '" + v + "' is not a number");
        opt.phi_J = x;
      } else if (a == "--phi-j-err") {
        if (!parse_number(v, x)) return usage_error("--phi-j-err: '" + v + "' is not a number");
        opt.phi_J_err = x;
      } else if (a == "--omega") {
        if (!parse_number(v, x)) return usage_error("--omega: '" + v + "' is not a number");
        opt.correction_omega = x;
      } else if (a == "--phi-range") {
        if (!parse_range(v, r)) return usage_error("--phi-range: '" + v + "' is not LO,HI with LO <= HI");
        opt.phi_range = r;
      } else if (a == "--gamma-dot-range") {
        if (!parse_range(v, r)) return usage_error("--gamma-dot-range: '" + v + "' is not LO,HI with LO <= HI");
        opt.gamma_dot_range = r;
      } else if (a == "--bootstrap" || a == "--bootstrap-seed") {
        if (!parse_number(v, x) || x < 0 || x != std::floor(x) || x > 4e9)
          return usage_error(a + ": '" + v + "' is not a non-negative integer");
        if (a == "--bootstrap") {
          opt.bootstrap = x > 100000 ? -1 : int(x);  // fit() rejects out-of-range counts
        } else {
          opt.bootstrap_seed = unsigned(x);
        }
      } else {
        return usage_error("unknown option " + a);
      }
      continue;
    }
    if (!path.empty()) return usage_error("more than one POINTS.csv given ('" + a + "')");
    path = a;
  }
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
