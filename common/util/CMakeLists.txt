add_library(sj_util sha256.cpp log.cpp)
target_include_directories(sj_util PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
target_link_libraries(sj_util PUBLIC spdlog::spdlog)

# build_info.hpp: provenance of this build (see build_info.hpp.in). Only its few includers
# recompile when a reconfigure changes it.
find_package(Git QUIET)
set(SJ_BUILD_GIT_REVISION "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse HEAD
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} RESULT_VARIABLE sj_git_rc
    OUTPUT_VARIABLE sj_git_rev OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(sj_git_rc EQUAL 0 AND sj_git_rev)
    set(SJ_BUILD_GIT_REVISION "${sj_git_rev}")
    execute_process(COMMAND ${GIT_EXECUTABLE} diff --quiet HEAD --
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} RESULT_VARIABLE sj_git_dirty ERROR_QUIET)
    if(NOT sj_git_dirty EQUAL 0)
      string(APPEND SJ_BUILD_GIT_REVISION "-dirty")
    endif()
  endif()
endif()
set(SJ_BUILD_TYPE "${CMAKE_BUILD_TYPE}")
string(TOUPPER "${CMAKE_BUILD_TYPE}" sj_build_type_upper)
# The top CMakeLists sets the project-wide compile options before adding common/; the warning
# list sits in a generator expression, which GENEX_STRIP drops (warnings do not change results).
get_directory_property(sj_dir_options COMPILE_OPTIONS)
string(GENEX_STRIP "${sj_dir_options}" sj_dir_options)
string(REPLACE ";" " " sj_dir_options "${sj_dir_options}")
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${sj_build_type_upper}} ${sj_dir_options}" SJ_BUILD_FLAGS)
string(REGEX REPLACE " +" " " SJ_BUILD_FLAGS "${SJ_BUILD_FLAGS}")
configure_file(build_info.hpp.in ${PROJECT_BINARY_DIR}/common/util/build_info.hpp @ONLY)
