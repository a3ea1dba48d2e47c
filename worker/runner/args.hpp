// A small argv parser for the runner's subcommands: positionals, `--opt VALUE` / `--opt=VALUE`,
// flags, and strict number parsing; every error names the option (exit status 2 by convention).
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/util/result.hpp"

namespace sj::worker {

struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;  // "--out" -> "r.h5"
  std::set<std::string> flags;                // "--help"

  std::optional<std::string> value(const std::string& opt) const;
  bool has(const std::string& flag) const { return flags.count(flag) > 0; }
};

// argv[0] is the subcommand's name and is skipped. `-h` is read as `--help`. An option given
// twice is an error rather than a silent last-one-wins.
Result<ParsedArgs> parse_args(int argc,
                              char** argv,
                              const std::set<std::string>& with_value,
                              const std::set<std::string>& flags);

// Whole-string, finite numbers; the error's field is the option name.
Result<double> parse_double_arg(const std::string& opt, const std::string& text);
Result<int64_t> parse_int_arg(const std::string& opt,
                              const std::string& text,
                              int64_t lo,
                              int64_t hi);

}  // namespace sj::worker
