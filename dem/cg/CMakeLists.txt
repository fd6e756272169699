# Coarse-graining (physics.md §6). grid.cpp is compiled into cvd_dem (the
# FEM samples the same grids); cvd_cg links it from there.
add_library(cvd_cg STATIC
  kernel.cpp
  samples.cpp
  sources.cpp
  coarse_grain.cpp
  wall_force.cpp
  cg_output.cpp
  profile.cpp
  cg_stage.cpp
)
target_include_directories(cvd_cg PUBLIC ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_cg PUBLIC cvd_dem OpenMP::OpenMP_CXX
                      PRIVATE fmt::fmt VTK::CommonCore VTK::CommonDataModel VTK::IOXML cvd_warnings)
