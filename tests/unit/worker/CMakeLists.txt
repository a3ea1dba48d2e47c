# Worker pieces that are pure functions: the default thread count, the throughput meter, the
# command-line conventions.
sj_add_gtest(NAME unit_worker SOURCES test_thread_count.cpp test_throughput.cpp test_cli.cpp
  LIBS sj_worker_lib LABELS unit)
