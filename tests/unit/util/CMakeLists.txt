sj_add_gtest(NAME util_test_sha256 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_sha256.cpp LIBS sj_util LABELS unit)
sj_add_gtest(NAME util_test_memory_policy SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_memory_policy.cpp LIBS sj_util LABELS unit)
