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

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cg/CMakeLists.txt)
  add_subdirectory(cg)
endif()
add_subdirectory(static)
