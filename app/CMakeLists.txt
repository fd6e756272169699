# Scene parsing (a library, so tests can call it) and the `cvd` executable.
add_library(cvd_scene STATIC
  budget.cpp
  scene_parser.cpp
  scene_writer.cpp
  toml_section.cpp
)
target_include_directories(cvd_scene PUBLIC ${CVD_INCLUDE_ROOT} ${PROJECT_BINARY_DIR}/generated)
# The scene needs only the modules' config headers and dem/derived.
target_link_libraries(cvd_scene PUBLIC cvd_dem PkgConfig::TOMLPP fmt::fmt PRIVATE cvd_warnings)

# Each subcommand is one file, app/cmd_*.cpp, registering itself at start-up;
# they are compiled into the executable directly (not a static library, whose
# unreferenced objects the linker would drop).
file(GLOB CVD_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(cvd main.cpp command_registry.cpp run_directory.cpp build_version.cpp ${CVD_COMMAND_SOURCES})
# The commit the binary is built from, refreshed at every build.
add_custom_target(cvd_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${PROJECT_BINARY_DIR}/generated/build_commit.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/write_commit.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/build_commit.hpp
  VERBATIM)
add_dependencies(cvd cvd_commit)
target_link_libraries(cvd PRIVATE cvd_scene cvd_process CLI11::CLI11 fmt::fmt cvd_warnings)
# Every module library that exists is linked into the executable.
foreach(lib cvd_dem cvd_cg cvd_static cvd_fem cvd_compare)
  if(TARGET ${lib})
    target_link_libraries(cvd PRIVATE ${lib})
  endif()
endforeach()
set_target_properties(cvd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# `cmake --install build --prefix P` gives P/bin/cvd; everything it reads at
# run time (mesh template, demo scene, report scripts) is embedded in it.
include(GNUInstallDirs)
install(TARGETS cvd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
