# Coarse-graining (physics.md §6). grid.cpp is compiled into cvd_dem (the
# FEM samples the same grids); cvd_cg links it from there.
add_library(cvd_cg STATIC
  kernel.cpp
  samples.cpp
  sources.cpp
  coarse_grain.cpp
  wall_force.cpp
)
target_include_directories(cvd_cg PUBLIC ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_cg PUBLIC cvd_dem OpenMP::OpenMP_CXX PRIVATE cvd_warnings)
