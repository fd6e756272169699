# Discrete-element engine. Sources are listed explicitly.
add_library(cvd_dem STATIC
  derived.cpp
  packing.cpp
  neighbour_list.cpp
  forces.cpp
  engine.cpp
  lammps_deck.cpp
  lammps_dump.cpp
  protocol.cpp
  dem_output.cpp
  checkpoint.cpp
  snapshot_io.cpp
  cg/grid.cpp
)
target_include_directories(cvd_dem PUBLIC ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_dem PUBLIC OpenMP::OpenMP_CXX fmt::fmt
                      PRIVATE nlohmann_json::nlohmann_json VTK::CommonCore VTK::CommonDataModel VTK::IOXML cvd_warnings)
target_compile_options(cvd_dem PRIVATE -O3)
# The force and integration loops: no FMA contraction (the same rounding as
# LAMMPS' and the scalar build's separate multiply and add), sqrt without
# errno so that the pair loop vectorises, and with CVD_NATIVE this CPU's
# 512-bit vectors and gathers (GCC 12 tunes Zen for no gathers; its scalar
# emulation made the loop slower than scalar code). These files include
# neither Eigen nor deal.II.
set(_dem_hot_flags -fno-math-errno -ffp-contract=off)
if(CVD_NATIVE)
  list(APPEND _dem_hot_flags -march=native -mprefer-vector-width=512)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND _dem_hot_flags -mtune-ctrl=use_gather_2parts,use_gather_4parts,use_gather)
  endif()
endif()
set_source_files_properties(forces.cpp engine.cpp neighbour_list.cpp
                            PROPERTIES COMPILE_OPTIONS "${_dem_hot_flags}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cg/CMakeLists.txt)
  add_subdirectory(cg)
endif()
add_subdirectory(static)
