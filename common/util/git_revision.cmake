# Writes OUT (build_revision.hpp) with the git revision of the checkout SRC, "-dirty" when tracked
# files differ from HEAD, "unknown" outside git. Runs at every build (the sj_build_revision target,
# common/util/CMakeLists.txt), so a result's provenance names the tree its binary was built from
# and not the one of the last configure. OUT is rewritten only when its text changes: only its
# few includers recompile, and only then.
# usage: cmake -DSRC=DIR -DOUT=FILE [-DGIT=git] -P git_revision.cmake
if(NOT GIT)
  set(GIT git)
endif()
set(revision "unknown")
execute_process(COMMAND ${GIT} rev-parse HEAD WORKING_DIRECTORY ${SRC} RESULT_VARIABLE rc
  OUTPUT_VARIABLE head OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(rc EQUAL 0 AND head)
  set(revision "${head}")
  execute_process(COMMAND ${GIT} diff --quiet HEAD -- WORKING_DIRECTORY ${SRC}
    RESULT_VARIABLE dirty ERROR_QUIET)
  if(NOT dirty EQUAL 0)
    string(APPEND revision "-dirty")
  endif()
endif()
set(text "// Generated at build time by common/util/git_revision.cmake: do not edit.
#pragma once

namespace sj::build {

inline constexpr const char* kGitRevision = \"${revision}\";

}  // namespace sj::build
")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
