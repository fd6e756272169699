# Analytic references (Boussinesq, layer, coarse-grained Boussinesq), profile
# metrics and fits, run-directory readers/writers and the report.
add_library(cvd_compare STATIC
  bessel.cpp
  boussinesq.cpp
  quadrature.cpp
  layer.cpp
  smoothed.cpp
  radial_table.cpp
  profile.cpp
  fit.cpp
)
target_include_directories(cvd_compare PUBLIC ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_compare PUBLIC Eigen3::Eigen PRIVATE cvd_warnings)
