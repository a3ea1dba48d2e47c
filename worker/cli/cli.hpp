// The command-line conventions of every shearjam executable, on CLI11: generated --help (with a
// lower-case "usage:" line), `--opt value` and `--opt=value`, environment fallbacks where an
// option declares one, an option given twice is an error, and every usage error is one stderr
// line "PROGRAM: --option: what is wrong (try --help)" with exit status 2.
#pragma once
#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace sj::worker::cli {

inline constexpr int kUsageExit = 2;

// An App named by its full command ("shearjam-worker run"), with the conventions above.
void configure(CLI::App& app);

// Parses argv (argv[0] is the command's own name and is skipped). Returns the exit status when
// the command must end now (0 after printing --help to stdout, 2 after a usage error), nullopt
// when it should go on.
std::optional<int> parse(CLI::App& app, int argc, char** argv);

// Prints "PROGRAM: WHAT (try --help)" on stderr and returns 2.
int usage_error(const CLI::App& app, const std::string& what);

// Accepts only whole-string finite numbers (CLI11 alone would take "nan" and "inf").
CLI::Validator finite_number();

}  // namespace sj::worker::cli
