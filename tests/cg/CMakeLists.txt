add_executable(cvd_cg_tests
  kernel_test.cpp
  balance_test.cpp
  wall_force_test.cpp
)
target_include_directories(cvd_cg_tests PRIVATE ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_cg_tests PRIVATE cvd_cg GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_cg_tests PRIVATE ${CVD_TEST_DEFINITIONS})
gtest_discover_tests(cvd_cg_tests DISCOVERY_TIMEOUT 60)
