add_library(sj_util sha256.cpp log.cpp)
target_include_directories(sj_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sj_util PUBLIC spdlog::spdlog)
