add_library(sj_spec job_spec.cpp)
target_link_libraries(sj_spec PUBLIC sj_util sj_dem nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(sj_spec PRIVATE SJ_ENGINE_VERSION="${SHEARJAM_ENGINE_VERSION}")
