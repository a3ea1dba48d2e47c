add_library(sj_util sha256.cpp)
target_include_directories(sj_util PUBLIC ${PROJECT_SOURCE_DIR})
