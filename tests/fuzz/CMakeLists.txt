# libFuzzer targets (SHEARJAM_FUZZ=ON, clang): one per input boundary that takes bytes from outside
# the process. scripts/fuzz.sh runs each for a few seconds; each is also a ctest (label "fuzz")
# that replays its seed corpus, so a fixed crash stays fixed. See tests/fuzz/README.md.
set(SJ_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

# sj_add_fuzzer(NAME name SOURCES ... LIBS ...): the binary fuzz_<name>, corpus corpus/<name>/.
function(sj_add_fuzzer)
  cmake_parse_arguments(F "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(fuzz_${F_NAME} ${F_SOURCES})
  target_link_libraries(fuzz_${F_NAME} PRIVATE ${F_LIBS})
  target_link_options(fuzz_${F_NAME} PRIVATE -fsanitize=fuzzer)
  # Replays every seed (no mutation): a crash or sanitizer report fails the test. The malloc
  # limit is scripts/fuzz.sh's (a single huge malloc that returns NULL is not a finding).
  add_test(NAME fuzz_${F_NAME}_corpus
           COMMAND fuzz_${F_NAME} -runs=0 -malloc_limit_mb=1048576 ${SJ_FUZZ_CORPUS}/${F_NAME})
  set_tests_properties(fuzz_${F_NAME}_corpus PROPERTIES LABELS fuzz TIMEOUT 120)
endfunction()

sj_add_fuzzer(NAME job_spec SOURCES fuzz_job_spec.cpp LIBS sj_spec)
sj_add_fuzzer(NAME points_csv SOURCES fuzz_points_csv.cpp LIBS sj_fit)
sj_add_fuzzer(NAME h5_file SOURCES fuzz_h5_file.cpp LIBS sj_h5)
sj_add_fuzzer(NAME routes SOURCES fuzz_routes.cpp LIBS sj_server_lib)
