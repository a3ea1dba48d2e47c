# The engine: std + Eigen + OpenMP only, no I/O (docs/architecture.md rule 2).
file(GLOB SJ_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sj_dem ${SJ_DEM_SOURCES})
target_link_libraries(sj_dem PUBLIC sj_util Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
