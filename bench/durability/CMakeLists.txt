# What durability costs: SQLite commits under synchronous=NORMAL vs FULL, and result/checkpoint
# writes with and without fsync (docs/reliability.md quotes its output).
add_executable(sj_bench_sync_cost sync_cost.cpp)
target_link_libraries(sj_bench_sync_cost PRIVATE sj_cli sj_server_lib)
