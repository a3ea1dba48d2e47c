# Speed/accuracy of quasi-static shear over dgamma, e_th and the relaxation (not a test).
add_executable(bench_qs_accuracy qs_accuracy.cpp)
target_link_libraries(bench_qs_accuracy PRIVATE sj_dem)
