# sj_h5: the HDF5 layout of spec/interfaces.md. HDF5 C API (only in h5_handle.cpp) + dem value types.
file(GLOB SJ_H5_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sj_h5 ${SJ_H5_SOURCES})
target_link_libraries(sj_h5 PUBLIC sj_dem PRIVATE HDF5::HDF5)
target_compile_definitions(sj_h5 PRIVATE SJ_ENGINE_VERSION="${SHEARJAM_ENGINE_VERSION}")
