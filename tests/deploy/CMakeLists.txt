# deploy/ recipes, tested as far as they run here: the Slurm script run directly with the
# environment of an array task, the Kubernetes manifests parsed and cross-checked with their
# containers' command lines executed, the Apptainer definition's run sections executed. Real
# server and worker processes on loopback; Debian's python3 (python3-yaml) drives them.
foreach(t sbatch k8s apptainer)
  add_test(NAME deploy_${t}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(deploy_${t} PROPERTIES LABELS integration TIMEOUT 300)
endforeach()
