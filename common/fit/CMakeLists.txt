# The fitting library: Ceres + Eigen + sj_util only; it never sees the engine (architecture rule 3).
add_library(sj_fit
  chi2_tail.cpp
  fit.cpp
  fit_engine.cpp
  fit_frictional.cpp
  fit_jammed_fraction.cpp
  fit_scaling.cpp
  points_csv.cpp
  registry.cpp
  seeds.cpp
  stability.cpp)
target_link_libraries(sj_fit PUBLIC sj_util PRIVATE Ceres::ceres Eigen3::Eigen)
