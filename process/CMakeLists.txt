# Child processes tied to cvd's life (process/child_process.hpp): used by the
# FEM (gmsh) and the command line (stages, mpiexec, the report's python).
add_library(cvd_process STATIC child_process.cpp)
target_include_directories(cvd_process PUBLIC ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_process PUBLIC fmt::fmt PRIVATE cvd_warnings)
