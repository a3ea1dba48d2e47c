# Benchmarks (not tests): each subfolder with a CMakeLists.txt is one benchmark program.
# Their arguments follow the project's conventions: target sj_cli (worker/cli, CLI11 only).
file(GLOB SJ_BENCH_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${SJ_BENCH_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
