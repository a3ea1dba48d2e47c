// CLI11 with shearjam's conventions (cli.hpp). CLI11's own messages are reworded here so that each
// starts with the option it is about.
#include "worker/cli/cli.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <regex>

namespace sj::worker::cli {
namespace {

// "--out: 1 required TEXT missing" -> "--out: needs a value"; "--out: At Most 1 required but
// received 2" -> "--out: given more than once"; anything else as CLI11 says it.
std::string reword(const CLI::ParseError& e) {
  const std::string what = e.what();
  static const std::regex missing(R"(^(\S+): \d+ required \S+ missing$)");
  static const std::regex twice(R"(^(\S+): At Most \d+ required but received \d+$)");
  std::smatch m;
  if (std::regex_match(what, m, missing)) return m[1].str() + ": needs a value";
  if (std::regex_match(what, m, twice)) return m[1].str() + ": given more than once";
  return what;
}

}  // namespace

void configure(CLI::App& app) {
  app.get_formatter()->label("Usage", "usage");
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::Throw);
  // Unknown options are collected rather than thrown so that the message can name them.
  app.allow_extras();
}

int usage_error(const CLI::App& app, const std::string& what) {
  std::fprintf(stderr, "%s: %s (try --help)\n", app.get_name().c_str(), what.c_str());
  return kUsageExit;
}

std::optional<int> parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    return usage_error(app, reword(e));
  }
  for (const std::string& extra : app.remaining())
    if (extra.size() > 1 && extra[0] == '-') {
      const std::string name = extra.substr(0, extra.find('='));
      return usage_error(app, name + ": unknown option");
    }
  if (!app.remaining().empty())
    return usage_error(app, "unexpected argument '" + app.remaining().front() + "'");
  return std::nullopt;
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v))
          return "must be a finite number (got '" + text + "')";
        return "";
      },
      "");  // no text in --help: the option's type already says it is a number
}

}  // namespace sj::worker::cli
