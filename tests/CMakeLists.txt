find_package(GTest REQUIRED)
include(GoogleTest)

# Code shared by the test suites lives in tests/support/ (#include "tests/support/...").
include_directories(${PROJECT_SOURCE_DIR})
# build_info.hpp: the tools this build found (app/mpi_launch.hpp starts MPI runs from it).
include_directories(${PROJECT_BINARY_DIR}/generated)

# Test data and tools the suites need, passed as compile definitions.
set(CVD_TEST_DEFINITIONS
  CVD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CVD_BINARY="$<TARGET_FILE:cvd>"
  CVD_LAMMPS="${LAMMPS_EXECUTABLE}"
  CVD_PYTHON="${CVD_PYTHON}"
  CVD_GMSH="${GMSH_EXECUTABLE}")

# The support library first: every suite's targets link it.
add_subdirectory(support)
link_libraries(cvd_test_support)

# One folder per module, each with its own CMakeLists.txt.
foreach(suite app dem cg static fem compare python install fuzz)
  add_subdirectory(${suite})
endforeach()
