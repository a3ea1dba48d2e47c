find_package(OpenMP REQUIRED)
add_executable(sj_bench_omp_overhead omp_overhead.cpp)
target_link_libraries(sj_bench_omp_overhead PRIVATE sj_cli sj_dem OpenMP::OpenMP_CXX)
