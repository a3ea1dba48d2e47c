add_library(sj_util sha256.cpp log.cpp memory_policy.cpp)
target_include_directories(sj_util PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
target_link_libraries(sj_util PUBLIC spdlog::spdlog)

# build_info.hpp: provenance of this build (see build_info.hpp.in), written at configure time;
# its git revision comes from build_revision.hpp, written at every build (git_revision.cmake), so
# it is the tree's at the build, not at the last configure. Only their few includers recompile,
# and only when the text changes.
find_package(Git QUIET)
set(sj_revision_header ${PROJECT_BINARY_DIR}/common/util/build_revision.hpp)
set(sj_revision_command ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${sj_revision_header}
    -DGIT=${GIT_EXECUTABLE} -P ${CMAKE_CURRENT_SOURCE_DIR}/git_revision.cmake)
execute_process(COMMAND ${sj_revision_command})  # so the header exists before the first build
add_custom_target(sj_build_revision ALL COMMAND ${sj_revision_command}
  BYPRODUCTS ${sj_revision_header} COMMENT "Reading the git revision for provenance" VERBATIM)
add_dependencies(sj_util sj_build_revision)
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
