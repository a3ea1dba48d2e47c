# JSON codecs of domain types (job spec, fit results). nlohmann-json + dem/fit value types.
file(GLOB SJ_SPEC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sj_spec ${SJ_SPEC_SOURCES})
target_link_libraries(sj_spec PUBLIC sj_util sj_dem nlohmann_json::nlohmann_json Eigen3::Eigen)
if(TARGET sj_fit)
  target_link_libraries(sj_spec PUBLIC sj_fit)
endif()
target_compile_definitions(sj_spec PRIVATE SJ_ENGINE_VERSION="${SHEARJAM_ENGINE_VERSION}")
