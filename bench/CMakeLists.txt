# Benchmarks (not tests): each subfolder with a CMakeLists.txt is one benchmark program.
# The project's argument conventions (worker/cli, CLI11 only), built on their own so that a
# benchmark links CLI11 and not the worker library.
add_library(sj_bench_cli STATIC ${PROJECT_SOURCE_DIR}/worker/cli/cli.cpp)
target_link_libraries(sj_bench_cli PUBLIC CLI11::CLI11)
file(GLOB SJ_BENCH_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${SJ_BENCH_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
