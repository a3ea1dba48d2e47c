file(GLOB SJ_DEM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${SJ_DEM_TESTS})
  get_filename_component(name ${src} NAME_WE)
  sj_add_gtest(NAME dem_${name} SOURCES ${src} LIBS sj_dem LABELS physics)  # one label: gtest_discover_tests splits lists
endforeach()
