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

# The hot loop (kernel.hpp's row form, scatter.hpp) is instantiated in
# coarse_grain.cpp. -fno-math-errno lets its sqrt vectorise (errno is never
# read). CVD_CG_NATIVE adds -O3 -march=native to this one file only: the
# binary then runs only on CPUs like the build machine, and no deal.II or
# Eigen code is compiled with it (their alignment ABI stays the default).
option(CVD_CG_NATIVE "Compile the coarse-graining hot loop with -O3 -march=native" OFF)
set(cvd_cg_hot_flags -fno-math-errno)
if(CVD_CG_NATIVE)
  list(APPEND cvd_cg_hot_flags -O3 -march=native)
endif()
set_source_files_properties(coarse_grain.cpp PROPERTIES COMPILE_OPTIONS "${cvd_cg_hot_flags}")
