# Unit tests of the server's store, points aggregation and in-process handlers.
file(GLOB SJ_SERVER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${SJ_SERVER_TESTS})
  get_filename_component(name ${src} NAME_WE)
  sj_add_gtest(NAME server_${name} SOURCES ${src} LIBS sj_server_lib LABELS unit TIMEOUT 120)
endforeach()
