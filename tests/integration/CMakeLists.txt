# Integration tests: real executables (shearjam-server, shearjam-worker, shearjam) on loopback
# with real SQLite files. One test executable per test_*.cpp. They run the binaries from
# SJ_BINARY_DIR, which ctest cannot build on demand: build the whole project first.
file(GLOB SJ_INTEGRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${SJ_INTEGRATION_TESTS})
  get_filename_component(name ${src} NAME_WE)
  set(libs sj_worker_lib sj_spec sj_util)
  # Service tests may prepare a real SQLite file through the store API before starting the server.
  if(name MATCHES "^test_service_")
    list(APPEND libs sj_server_lib)
  endif()
  # Workers default to the machine's (or allocation's) thread count; the suite runs several
  # processes at once on small machines, so one thread each unless a test says otherwise.
  sj_add_gtest(NAME integration_${name} SOURCES ${src}
    LIBS ${libs} LABELS integration TIMEOUT 300 ENVIRONMENT SHEARJAM_THREADS=1)
endforeach()
