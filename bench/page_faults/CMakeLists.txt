# Linux and glibc only: it times page faults and glibc's allocator settings.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_executable(sj_bench_page_faults page_faults.cpp)
  target_link_libraries(sj_bench_page_faults PRIVATE sj_cli sj_util)
endif()
