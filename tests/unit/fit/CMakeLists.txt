# Fitting library tests: synthetic recovery, error calibration, degenerate data, CSV, JSON, CLI.
sj_add_gtest(NAME test_fit_models
  SOURCES test_fit_jammed_fraction.cpp test_fit_scaling.cpp test_fit_frictional.cpp
          test_fit_bootstrap.cpp test_fit_seeds.cpp test_fit_quality.cpp
  LIBS sj_fit
  LABELS unit)
sj_add_gtest(NAME test_fit_io
  SOURCES test_points_csv.cpp test_fit_json.cpp test_fit_cli.cpp test_fit_registry.cpp
  LIBS sj_fit sj_spec
  LABELS unit)
# The CLI tests run the real shearjam binary.
if(TARGET shearjam)
  add_dependencies(test_fit_io shearjam)
endif()
