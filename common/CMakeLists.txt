# What every module shares, header-only: the 3-vector (vec3.hpp), the
# message for a file that could not be written (write_failure.hpp), the
# lookup of a JSON value that may be absent (json_path.hpp) and the one way
# CSV tables write their numbers (csv_number.hpp).
add_library(cvd_common INTERFACE)
target_include_directories(cvd_common INTERFACE ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_common INTERFACE nlohmann_json::nlohmann_json fmt::fmt)
