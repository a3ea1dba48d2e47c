# HDF5 layout tests: real files in a per-test temporary directory.
file(GLOB SJ_H5_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${SJ_H5_TESTS})
  get_filename_component(name ${src} NAME_WE)
  sj_add_gtest(NAME ${name} SOURCES ${src} LIBS sj_h5 LABELS unit TIMEOUT 60)
endforeach()
