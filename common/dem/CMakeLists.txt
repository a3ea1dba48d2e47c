# The engine: std + Eigen + OpenMP only, no I/O (docs/architecture.md rule 2). Its threads are
# a std::thread team (thread_team.hpp); OpenMP gives the simd loops and the wall clock.
find_package(Threads REQUIRED)
file(GLOB SJ_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sj_dem ${SJ_DEM_SOURCES})
target_link_libraries(sj_dem PUBLIC sj_util Eigen3::Eigen Threads::Threads PRIVATE OpenMP::OpenMP_CXX)
# sqrt without the errno branch (the kernels never take the root of a negative number), and no
# floating-point traps assumed, so the contact law's selects may compute both sides and the pair
# math and the maxima over disks vectorize. Neither changes a result bit (IEEE sqrt either way;
# traps are never enabled).
set_source_files_properties(forces.cpp drift.cpp observables.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
