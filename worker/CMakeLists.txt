# shearjam-worker (local runner + queue worker) and shearjam (user CLI). Each component keeps
# its sources in its own folder: cli/ (argument conventions), runner/ (run, forces, provenance),
# service/ (server client, poll loop), fit/ (fit CLI).
# The argument conventions on their own (CLI11 only), so bench/ programs share them without the
# worker library.
file(GLOB SJ_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_library(sj_cli STATIC ${SJ_CLI_SOURCES})
target_link_libraries(sj_cli PUBLIC CLI11::CLI11)

file(GLOB SJ_WORKER_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/runner/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/service/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fit/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/subcommands.cpp)
add_library(sj_worker_lib STATIC ${SJ_WORKER_SOURCES})
target_link_libraries(sj_worker_lib PUBLIC sj_util sj_dem sj_spec nlohmann_json::nlohmann_json
  PkgConfig::HTTPLIB Threads::Threads sj_cli spdlog::spdlog)
foreach(lib sj_h5 sj_fit)
  if(TARGET ${lib})
    target_link_libraries(sj_worker_lib PUBLIC ${lib})
  endif()
endforeach()

add_executable(shearjam-worker worker_main.cpp)
target_link_libraries(shearjam-worker PRIVATE sj_worker_lib)
add_executable(shearjam shearjam_main.cpp)
target_link_libraries(shearjam PRIVATE sj_worker_lib)
