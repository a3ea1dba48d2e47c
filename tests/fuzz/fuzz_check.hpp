// What a fuzz target does when an invariant breaks: print it and abort, so libFuzzer saves the
// input as a crash (a plain assert would vanish under NDEBUG).
#pragma once
#include <cstdio>
#include <cstdlib>
#include <string>

namespace sj::fuzz {

[[noreturn]] inline void broken(const std::string& what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what.c_str());
  std::abort();
}

inline void require(bool ok, const std::string& what) {
  if (!ok) broken(what);
}

}  // namespace sj::fuzz
