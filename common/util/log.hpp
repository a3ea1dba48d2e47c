// One logger for every executable: spdlog to stderr, each line stamped with an ISO 8601 UTC time
// and the program name, so that server, worker and client logs interleave readably. Use
// spdlog::info/warn/error after sj::log::init; never log a secret (tokens, Authorization headers).
#pragma once

#include <string>

namespace sj::log {

// Sets the default logger (stderr, ISO timestamps, "[program]"); level from SHEARJAM_LOG_LEVEL
// (trace|debug|info|warn|error|off), default info. Safe to call more than once.
void init(const std::string& program);

}  // namespace sj::log
