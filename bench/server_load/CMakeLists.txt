# Load generator for shearjam-server: submission and read throughput with latency percentiles.
add_executable(sj_bench_server_load server_load.cpp)
target_link_libraries(sj_bench_server_load PRIVATE sj_cli PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  Threads::Threads)
target_compile_definitions(sj_bench_server_load PRIVATE SJ_BINARY_DIR="${PROJECT_BINARY_DIR}")

# Capacity: simulated workers and dashboard readers at once, optionally against a second build.
add_executable(sj_bench_server_capacity capacity.cpp)
target_link_libraries(sj_bench_server_capacity PRIVATE sj_cli PkgConfig::HTTPLIB
  nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(sj_bench_server_capacity PRIVATE SJ_BINARY_DIR="${PROJECT_BINARY_DIR}")
