# Frictional vs frictionless step cost on one prepared state (not a test; run.py drives it).
add_executable(bench_friction_throughput friction_throughput.cpp)
target_link_libraries(bench_friction_throughput PRIVATE sj_cli sj_dem)
