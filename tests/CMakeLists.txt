# GoogleTest suite, run through ctest. Labels (one per test): unit, physics (the engine), integration, browser.
find_package(GTest REQUIRED)
include(GoogleTest)

# Every unit-labelled test binary, so scripts/sanitize.sh can build just those.
add_custom_target(sj_unit_tests)

# sj_add_gtest(NAME name SOURCES ... LIBS ... LABELS ... [TIMEOUT s])
function(sj_add_gtest)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${T_NAME} PRIVATE
    SJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SJ_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  if("unit" IN_LIST T_LABELS)
    add_dependencies(sj_unit_tests ${T_NAME})
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()

foreach(sub unit/util unit/dem unit/spec unit/h5 unit/fit unit/server integration browser)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
if(SHEARJAM_FUZZ)
  add_subdirectory(fuzz)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.sh)
  add_test(NAME check_includes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.sh ${PROJECT_SOURCE_DIR})
  set_tests_properties(check_includes PROPERTIES LABELS unit)
endif()
