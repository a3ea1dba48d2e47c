# Fault tests (issue 12 item 3): real shearjam-server and shearjam-worker processes on loopback,
# killed (-9), stopped, or starved of disk at exact protocol phases; every test ends with the
# same invariant checks (store_invariants.hpp). Tests that need mount(2) (a small tmpfs for a
# full or read-only data directory) skip themselves when it is not allowed.
add_library(sj_fault_support STATIC store_invariants.cpp)
target_link_libraries(sj_fault_support PUBLIC sj_h5 sj_spec nlohmann_json::nlohmann_json
  SQLite::SQLite3)

file(GLOB SJ_FAULT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${SJ_FAULT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  sj_add_gtest(NAME faults_${name} SOURCES ${src}
    LIBS sj_fault_support sj_server_lib sj_spec sj_util PkgConfig::HTTPLIB Threads::Threads
    LABELS faults TIMEOUT 120)
endforeach()
