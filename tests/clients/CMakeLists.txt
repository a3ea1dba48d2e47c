# The Python client's tests (label client): the campaign format, progress and refinement plans on
# plain data, then the package against a real shearjam-server and real workers on loopback, its
# pip install, and the dashboard's api.js against the same server's real replies.
# Debian's python (the client needs only the standard library; its venv gets Debian's setuptools).
find_program(SJ_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SJ_PYTHON3)
  find_program(SJ_PYTHON3 NAMES python3 REQUIRED)
endif()

set(client_env "SJ_BINARY_DIR=${PROJECT_BINARY_DIR}" "PYTHONDONTWRITEBYTECODE=1")

# sj_add_client_test(NAME module [TIMEOUT s] [SERIAL]): `python -m unittest MODULE` in this folder.
function(sj_add_client_test name module)
  cmake_parse_arguments(T "SERIAL" "TIMEOUT" "" ${ARGN})
  add_test(NAME ${name} COMMAND ${SJ_PYTHON3} -m unittest -v ${module}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS client TIMEOUT ${T_TIMEOUT} ENVIRONMENT "${client_env}")
  if(T_SERIAL)
    # Their workers would compete with parallel ctest jobs for the same cores.
    set_tests_properties(${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
endfunction()

sj_add_client_test(client_sweeps test_sweeps TIMEOUT 30)
sj_add_client_test(client_progress test_progress TIMEOUT 30)
sj_add_client_test(client_refine_plan test_refine_plan TIMEOUT 30)
sj_add_client_test(client_api test_client_api TIMEOUT 400 SERIAL)
sj_add_client_test(client_cli test_cli TIMEOUT 400 SERIAL)
sj_add_client_test(client_docs_example test_docs_example TIMEOUT 400 SERIAL)
# The client's side of contracts.md's queue additions (requeue, priority): they need the server
# side of helper "store".
sj_add_client_test(client_queue_contract test_client_contract TIMEOUT 120)
sj_add_client_test(client_refine test_refine_e2e.Refine.test_plan TIMEOUT 400 SERIAL)
# refine's submission at a priority: needs {"jobs": [...], "priority": P} (helper "store").
sj_add_client_test(client_refine_submit test_refine_e2e.Refine.test_submit TIMEOUT 400 SERIAL)

add_test(NAME client_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${SJ_PYTHON3}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(client_install PROPERTIES LABELS client TIMEOUT 400 SKIP_RETURN_CODE 77
  ENVIRONMENT "${client_env}")

# The dashboard's api.js against a real server's replies (needs node only, no browser or npm).
add_test(NAME client_api_js_contract
  COMMAND bash -c "command -v node >/dev/null || { echo 'SKIP: node is not installed (scripts/setup-web.sh)'; exit 77; }; exec node --test api_contract.test.mjs"
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(client_api_js_contract PROPERTIES LABELS client TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
  ENVIRONMENT "${client_env}")
