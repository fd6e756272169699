cmake_minimum_required(VERSION 3.20)

# Release unless told otherwise. Set before project() and before deal.II's
# macros run: DEAL_II_INITIALIZE_CACHED_VARIABLES would default to Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

project(cvd VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CVD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CVD_BUILD_BENCH "Build the benchmarks" ON)
# The DEM's hot loops (dem/CMakeLists.txt) are compiled once per
# instruction set and chosen at run time by what the CPU has, so one binary
# runs on any x86-64. Only files that include neither Eigen nor deal.II get
# the flags (their alignment ABI depends on them).
option(CVD_DEM_AVX512 "Build the AVX-512 variant of the DEM pair kernel (run-time dispatch)" ON)
option(CVD_DEM_AVX2 "Build the AVX2 variant of the DEM pair kernel (run-time dispatch)" ON)
option(CVD_WERROR "Treat warnings in the project's own code as errors" OFF)

# ---- dependencies (all Debian packages; .ci/run installs them) -------------
# The project's own find modules (cmake/Find*.cmake).
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
find_package(OpenMP REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Boost.Math (header-only: the Brent minimiser of compare/constants_fit.cpp).
find_package(Boost 1.74 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
# SuiteSparse's sparse Cholesky for the static routes (cmake/FindCHOLMOD.cmake).
find_package(CHOLMOD REQUIRED)

# gmsh: the binary runs meshes/box.geo; the library is optional for readers.
find_program(GMSH_EXECUTABLE gmsh REQUIRED)
# LAMMPS (Debian's `lmp`) is the reference engine for the DEM tests.
find_program(LAMMPS_EXECUTABLE NAMES lmp lmp_serial lmp_stable)
# Every MPI launch (the FEM stages of `cvd run --np`, the tests, the
# benchmarks) goes through FindMPI's launcher with CVD_MPIEXEC_PREFLAGS
# before `-np N`. OpenMPI's launcher refuses root and more ranks than cores
# unless told so; those flags go to OpenMPI's launcher only (others reject
# them). app/build_info.hpp.in carries the list into the code.
if(NOT MPIEXEC_EXECUTABLE)
  message(FATAL_ERROR "FindMPI found no MPI launcher (mpiexec); install openmpi-bin or set MPIEXEC_EXECUTABLE")
endif()
execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE _mpiexec_version
                ERROR_VARIABLE _mpiexec_version RESULT_VARIABLE _mpiexec_rc)
if(_mpiexec_version MATCHES "Open MPI|OpenRTE|open-mpi")
  set(CVD_MPIEXEC_PREFLAGS --allow-run-as-root --oversubscribe)
else()
  set(CVD_MPIEXEC_PREFLAGS "")
endif()
# As C++ string literals for build_info.hpp, each with its comma: "a", "b",
list(TRANSFORM CVD_MPIEXEC_PREFLAGS PREPEND "\"" OUTPUT_VARIABLE _preflags_quoted)
list(TRANSFORM _preflags_quoted APPEND "\",")
string(JOIN " " CVD_MPIEXEC_PREFLAGS_CXX ${_preflags_quoted})

# Charts: Debian's python3 with matplotlib (the first python3 on PATH may
# lack numpy), resolved here and checked.
find_program(CVD_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT CVD_PYTHON)
  find_program(CVD_PYTHON NAMES python3 REQUIRED)
endif()
execute_process(COMMAND ${CVD_PYTHON} -c "import matplotlib"
                RESULT_VARIABLE _mpl_rc OUTPUT_QUIET ERROR_QUIET)
if(NOT _mpl_rc EQUAL 0)
  message(FATAL_ERROR "${CVD_PYTHON} cannot import matplotlib (apt-get install python3-matplotlib)")
endif()

# Warnings for the project's own code only (kept off third-party headers by
# marking them SYSTEM through their imported targets).
add_library(cvd_warnings INTERFACE)
target_compile_options(cvd_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wno-unknown-pragmas $<$<BOOL:${CVD_WERROR}>:-Werror>)

# The repository root is the include root: #include "dem/contact_law.hpp".
set(CVD_INCLUDE_ROOT ${PROJECT_SOURCE_DIR})

configure_file(app/build_info.hpp.in ${PROJECT_BINARY_DIR}/generated/build_info.hpp @ONLY)

add_subdirectory(common)
add_subdirectory(process)
add_subdirectory(dem)
add_subdirectory(fem)
add_subdirectory(compare)
add_subdirectory(app)

if(CVD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CVD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
