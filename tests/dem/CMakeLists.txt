add_executable(cvd_dem_tests
  contact_law_test.cpp
  packing_test.cpp
  vacancies_test.cpp
  size_dispersity_test.cpp
  engine_test.cpp
  lammps_compare_test.cpp
  lammps_polydisperse_settle_test.cpp
  lammps_dump_test.cpp
  checkpoint_test.cpp
  run_directory_test.cpp
  vtk_output_test.cpp
  cli_test.cpp
  load_ramp_test.cpp
  thread_picker_test.cpp
  dem_stage_test.cpp
)
target_link_libraries(cvd_dem_tests PRIVATE cvd_dem cvd_dem_stage cvd_scene nlohmann_json::nlohmann_json GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_dem_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_dem_tests cvd)
gtest_discover_tests(cvd_dem_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dem)
