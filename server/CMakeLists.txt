# shearjam-server: HTTP API + SQLite job queue + fits (docs/service.md). sj_server_lib holds all
# but main() so tests can run the handlers and the store in-process.
file(GLOB SJ_SERVER_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/handlers/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/store/*.cpp)
list(REMOVE_ITEM SJ_SERVER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(sj_server_lib STATIC ${SJ_SERVER_SOURCES})
# zlib: JSON replies are gzipped at a cheap level here (server/http_json.cpp), not by httplib.
find_package(ZLIB REQUIRED)
target_link_libraries(sj_server_lib PUBLIC sj_util sj_spec nlohmann_json::nlohmann_json
  PkgConfig::HTTPLIB SQLite::SQLite3 Threads::Threads ZLIB::ZLIB CLI11::CLI11)
if(TARGET sj_fit)
  target_link_libraries(sj_server_lib PUBLIC sj_fit)
endif()
target_compile_definitions(sj_server_lib PRIVATE
  SJ_DEFAULT_WEB_ROOT="${PROJECT_SOURCE_DIR}/web-ui")

add_executable(shearjam-server main.cpp)
target_link_libraries(shearjam-server PRIVATE sj_server_lib)
