# What the test suites share (test_support.hpp): running commands, files,
# tables, snapshots' states, the tiny scene.
add_library(cvd_test_support STATIC test_support.cpp)
target_link_libraries(cvd_test_support PRIVATE cvd_dem cvd_warnings)
