# Scene parsing (a library, so tests can call it) and the `cvd` executable.
add_library(cvd_scene STATIC
  budget.cpp
  scene_parser.cpp
  scene_writer.cpp
  toml_section.cpp
)
target_include_directories(cvd_scene PUBLIC ${CVD_INCLUDE_ROOT} ${PROJECT_BINARY_DIR}/generated)
# The scene needs only the modules' config headers, dem/derived and the
# FEM's deal.II-free part (fem.accuracy chooses the mesh at parse time).
target_link_libraries(cvd_scene PUBLIC cvd_dem cvd_fem_model PkgConfig::TOMLPP fmt::fmt PRIVATE cvd_warnings)

# Each subcommand is one file, app/cmd_*.cpp, registering itself at start-up;
# they are compiled into the executable directly (not a static library, whose
# unreferenced objects the linker would drop). Listed by name: a missing one
# is a configure error, not a smaller binary.
set(CVD_COMMAND_SOURCES
  cmd_cg.cpp
  cmd_check.cpp
  cmd_compare.cpp
  cmd_dem.cpp
  cmd_demo.cpp
  cmd_fem.cpp
  cmd_fit.cpp
  cmd_lammps.cpp
  cmd_report.cpp
  cmd_run.cpp
  cmd_study.cpp
)
add_executable(cvd main.cpp command_registry.cpp chart_script.cpp run_directory.cpp build_version.cpp study_cluster.cpp study_validity.cpp
               ${CVD_COMMAND_SOURCES})
# The commit the binary is built from, refreshed at every build.
add_custom_target(cvd_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${PROJECT_BINARY_DIR}/generated/build_commit.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/write_commit.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/build_commit.hpp
  VERBATIM)
add_dependencies(cvd cvd_commit)
target_link_libraries(cvd PRIVATE cvd_scene cvd_process CLI11::CLI11 fmt::fmt cvd_warnings)
# Every module is part of the executable; a missing one fails here, at configure time.
target_link_libraries(cvd PRIVATE cvd_dem cvd_dem_stage cvd_cg cvd_static cvd_fem cvd_compare)
set_target_properties(cvd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# `cmake --install build --prefix P` gives P/bin/cvd; everything it reads at
# run time (mesh template, demo scene, report scripts) is embedded in it.
include(GNUInstallDirs)
install(TARGETS cvd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
