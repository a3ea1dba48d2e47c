// Implementation of the runner's argv parser (args.hpp).
#include "worker/runner/args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace sj::worker {

std::optional<std::string> ParsedArgs::value(const std::string& opt) const {
  auto it = values.find(opt);
  if (it == values.end()) return std::nullopt;
  return it->second;
}

Result<ParsedArgs> parse_args(int argc,
                              char** argv,
                              const std::set<std::string>& with_value,
                              const std::set<std::string>& flags) {
  ParsedArgs a;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "-h") arg = "--help";
    if (arg.size() < 2 || arg.compare(0, 2, "--") != 0 || arg == "--") {
      a.positional.push_back(arg);
      continue;
    }
    std::string name = arg, val;
    bool inline_value = false;
    if (auto eq = arg.find('='); eq != std::string::npos) {
      name = arg.substr(0, eq);
      val = arg.substr(eq + 1);
      inline_value = true;
    }
    if (flags.count(name)) {
      if (inline_value) return Error{name, "takes no value"};
      a.flags.insert(name);
    } else if (with_value.count(name)) {
      if (!inline_value) {
        if (i + 1 >= argc) return Error{name, "needs a value"};
        val = argv[++i];
      }
      if (!a.values.emplace(name, val).second) return Error{name, "given more than once"};
    } else {
      return Error{name, "unknown option"};
    }
  }
  return a;
}

Result<double> parse_double_arg(const std::string& opt, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v))
    return Error{opt, "must be a finite number (got '" + text + "')"};
  return v;
}

Result<int64_t> parse_int_arg(const std::string& opt,
                              const std::string& text,
                              int64_t lo,
                              int64_t hi) {
  errno = 0;
  char* end = nullptr;
  long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || v < lo || v > hi)
    return Error{opt, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                          "] (got '" + text + "')"};
  return int64_t(v);
}

}  // namespace sj::worker
