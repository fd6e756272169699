add_executable(cvd_static_tests
  cluster_null_space_test.cpp
  contact_stiffness_test.cpp
  linear_path_test.cpp
  linear_response_test.cpp
  linear_route_cli_test.cpp
  minimiser_test.cpp
  spread_sizes_route_test.cpp
  unstable_balance_test.cpp
  network_stiffness_test.cpp
  settled_from_cli_test.cpp
  static_route_cli_test.cpp
  load_ramp_cli_test.cpp
)
target_link_libraries(cvd_static_tests PRIVATE cvd_static cvd_scene nlohmann_json::nlohmann_json GTest::gtest_main cvd_warnings)
add_dependencies(cvd_static_tests cvd)
target_compile_definitions(cvd_static_tests PRIVATE ${CVD_TEST_DEFINITIONS})
gtest_discover_tests(cvd_static_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS static)

# `cvd report` with a routes CSV (needs the comparison stage and its synthetic run directory).
add_executable(cvd_static_report_tests routes_report_test.cpp ${PROJECT_SOURCE_DIR}/tests/compare/synthetic_run.cpp)
target_link_libraries(cvd_static_report_tests PRIVATE cvd_compare cvd_scene fmt::fmt nlohmann_json::nlohmann_json
                      GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_static_report_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_static_report_tests cvd)
gtest_discover_tests(cvd_static_report_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS static)
