add_executable(cvd_app_tests
  scene_parser_test.cpp
  bad_scene_test.cpp
  derived_numbers_test.cpp
  snapshot_io_test.cpp
  grid_test.cpp
  cli_test.cpp
  process_test.cpp
)
target_link_libraries(cvd_app_tests PRIVATE cvd_scene cvd_process GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_app_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_app_tests cvd)
gtest_discover_tests(cvd_app_tests DISCOVERY_TIMEOUT 60)
