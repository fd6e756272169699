# FEM speed against accuracy (not a test): `cmake --build build --target bench_fem`
# or run bench/fem/convergence.py directly (see its --help).
set(_bench_fem_mpiexec_flags "")
foreach(_flag ${CVD_MPIEXEC_PREFLAGS})
  list(APPEND _bench_fem_mpiexec_flags "--mpiexec-flag=${_flag}")
endforeach()
add_custom_target(bench_fem
  COMMAND ${CVD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/convergence.py
          --cvd $<TARGET_FILE:cvd> --mpiexec ${MPIEXEC_EXECUTABLE} ${_bench_fem_mpiexec_flags}
          --out ${PROJECT_BINARY_DIR}/bench/fem
  DEPENDS cvd
  USES_TERMINAL
  COMMENT "FEM: base sigma_zz error against the finest solution vs DOFs and wall time")
