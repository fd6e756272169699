# What every module shares, header-only: the 3-vector (vec3.hpp) and the
# message for a file that could not be written (write_failure.hpp).
add_library(cvd_common INTERFACE)
target_include_directories(cvd_common INTERFACE ${CVD_INCLUDE_ROOT})
