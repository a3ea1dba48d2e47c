# Calibration and cost of the three fits over many noise seeds (not a test: prints numbers).
add_executable(bench_fit_accuracy fit_accuracy.cpp)
target_link_libraries(bench_fit_accuracy PRIVATE sj_cli sj_fit)
