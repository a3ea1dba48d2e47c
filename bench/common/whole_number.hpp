// A CLI11 check for the benchmarks' counts: a whole number no smaller than a minimum, with a
// message that says so (CLI11's Range quotes the type's whole span, and on "x" too).
#pragma once
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdlib>
#include <string>

namespace sj::bench {

inline CLI::Validator whole_number_at_least(long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || errno == ERANGE || v < min)
          return "must be a whole number >= " + std::to_string(min) + " (got '" + text + "')";
        return "";
      },
      "");
}

}  // namespace sj::bench
