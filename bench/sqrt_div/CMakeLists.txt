# x86-64 only: it times the x86 vector widths of the force kernel's math stage.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_executable(sj_bench_sqrt_div sqrt_div.cpp)
  target_link_libraries(sj_bench_sqrt_div PRIVATE sj_cli)
endif()
