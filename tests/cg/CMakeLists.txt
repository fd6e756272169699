add_executable(cvd_cg_tests
  kernel_test.cpp
  balance_test.cpp
  wall_force_test.cpp
  cmd_cg_test.cpp
  dem_packing_test.cpp
  profile_test.cpp
  stage_integrity_test.cpp
  row_interval_test.cpp
)
target_include_directories(cvd_cg_tests PRIVATE ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_cg_tests PRIVATE cvd_cg cvd_scene VTK::CommonCore VTK::CommonDataModel VTK::IOXML
                      nlohmann_json::nlohmann_json GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_cg_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_cg_tests cvd)
gtest_discover_tests(cvd_cg_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cg)
