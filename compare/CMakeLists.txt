# Analytic references (Boussinesq, layer, coarse-grained Boussinesq), profile
# metrics and fits, run-directory readers/writers and the report.
add_library(cvd_compare STATIC
  boussinesq.cpp
  quadrature.cpp
  layer.cpp
  smoothed.cpp
  radial_table.cpp
  profile.cpp
  anisotropy.cpp
  constants_fit.cpp
  fit.cpp
  kernel_convolution.cpp
  map_smoothing.cpp
  base_force_smoothing.cpp
  comparison.cpp
  metrics_json.cpp
  verdict.cpp
  ensemble.cpp
  run_dir_io.cpp
  run_dir_reader.cpp
)
target_include_directories(cvd_compare PUBLIC ${CVD_INCLUDE_ROOT})
# FFTW (Debian's libfftw3-dev) for the kernel average's convolution (compare/kernel_convolution.hpp).
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
# OpenMP shares an expensive reference's radial-table nodes and a base map's points among threads
# (compare/radial_table.cpp, compare/base_force_smoothing.cpp).
target_link_libraries(cvd_compare PUBLIC cvd_common Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE fmt::fmt cvd_warnings
                      PkgConfig::FFTW3 Boost::headers OpenMP::OpenMP_CXX)

# The report script, embedded in the binary (compare/report_script.hpp).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report.py CVD_REPORT_SCRIPT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report.py)
configure_file(report_script.hpp.in ${PROJECT_BINARY_DIR}/generated/report_script.hpp @ONLY)

# The force-sweep page of `cvd study` (compare/study_script.hpp), embedded the same way.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/study_report.py CVD_STUDY_SCRIPT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/study_report.py)
configure_file(study_script.hpp.in ${PROJECT_BINARY_DIR}/generated/study_script.hpp @ONLY)

# The validity map of a list of studies (compare/validity_script.hpp), embedded the same way.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/validity_report.py CVD_VALIDITY_SCRIPT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validity_report.py)
configure_file(validity_script.hpp.in ${PROJECT_BINARY_DIR}/generated/validity_script.hpp @ONLY)

# The reader package the three scripts import (python/cvd_io, the user's
# package), embedded beside them (compare/python_package.hpp). Listed by
# name: a file missing from the package is a configure error.
foreach(_module __init__ pages run snapshot tables)
  string(TOUPPER ${_module} _name)
  string(REPLACE "__" "" _name ${_name})
  file(READ ${PROJECT_SOURCE_DIR}/python/cvd_io/${_module}.py CVD_IO_${_name})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/cvd_io/${_module}.py)
endforeach()
configure_file(python_package.hpp.in ${PROJECT_BINARY_DIR}/generated/python_package.hpp @ONLY)

# The built-in demo scene of `cvd demo`, from scenes/demo.toml (one source).
file(READ ${PROJECT_SOURCE_DIR}/scenes/demo.toml CVD_DEMO_SCENE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/demo.toml)
configure_file(demo_scene.hpp.in ${PROJECT_BINARY_DIR}/generated/demo_scene.hpp @ONLY)

# Tool versions recorded in compare/metrics.json.
configure_file(compare_versions.hpp.in ${PROJECT_BINARY_DIR}/generated/compare_versions.hpp @ONLY)
