add_executable(cvd_compare_tests
  bessel_test.cpp
  boussinesq_test.cpp
  layer_test.cpp
  smoothed_test.cpp
  kernel_average_test.cpp
  metrics_test.cpp
  anisotropy_test.cpp
  verdict_test.cpp
  kernel_convolution_test.cpp
)
target_link_libraries(cvd_compare_tests PRIVATE cvd_compare GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_compare_tests PRIVATE ${CVD_TEST_DEFINITIONS})
gtest_discover_tests(cvd_compare_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS compare)

# The command line on run directories (cvd compare, cvd report, headless Chromium).
add_executable(cvd_compare_cli_tests
  run_dir_test.cpp
  synthetic_run.cpp
)
target_link_libraries(cvd_compare_cli_tests PRIVATE cvd_compare cvd_scene fmt::fmt nlohmann_json::nlohmann_json
                      GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_compare_cli_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_compare_cli_tests cvd)
gtest_discover_tests(cvd_compare_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS compare)

# `cvd run` end to end on a tiny scene (needs the DEM, CG and FEM stages).
add_executable(cvd_compare_pipeline_tests run_pipeline_test.cpp)
target_link_libraries(cvd_compare_pipeline_tests PRIVATE cvd_scene cvd_dem cvd_compare nlohmann_json::nlohmann_json GTest::gtest_main
                      cvd_warnings)
target_compile_definitions(cvd_compare_pipeline_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_compare_pipeline_tests cvd)
gtest_discover_tests(cvd_compare_pipeline_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS compare)

# `cvd demo`: its built-in scene, and the whole demo end to end (about a
# minute on two cores; label demo, so that `ctest -LE demo` leaves it out).
add_executable(cvd_compare_demo_tests demo_test.cpp)
target_link_libraries(cvd_compare_demo_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_compare_demo_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_compare_demo_tests cvd)
gtest_discover_tests(cvd_compare_demo_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 400 LABELS "compare;demo")

# The base-force kernel on the continuum partners, against the DEM's own
# base-force map code (links the CG module for that).
add_executable(cvd_compare_base_force_tests base_force_smoothing_test.cpp side_wall_fraction_test.cpp)
target_link_libraries(cvd_compare_base_force_tests PRIVATE cvd_compare cvd_cg GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_compare_base_force_tests PRIVATE ${CVD_TEST_DEFINITIONS})
gtest_discover_tests(cvd_compare_base_force_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS compare)

# `cvd study` (a force sweep) on a tiny scene without FEM.
add_executable(cvd_compare_study_tests study_test.cpp)
target_link_libraries(cvd_compare_study_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_compare_study_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_compare_study_tests cvd)
gtest_discover_tests(cvd_compare_study_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS compare)

# `cvd study` over a list of studies and its validity map, on tiny scenes without FEM.
add_executable(cvd_compare_study_list_tests study_list_test.cpp)
target_link_libraries(cvd_compare_study_list_tests PRIVATE cvd_common GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_compare_study_list_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_compare_study_list_tests cvd)
gtest_discover_tests(cvd_compare_study_list_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS compare)

# `cvd study --lammps` / `--collect` end to end with Debian's lmp under mpirun.
add_executable(cvd_compare_study_cluster_tests study_cluster_test.cpp)
target_link_libraries(cvd_compare_study_cluster_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main
                      cvd_warnings)
target_compile_definitions(cvd_compare_study_cluster_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_compare_study_cluster_tests cvd)
gtest_discover_tests(cvd_compare_study_cluster_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS compare)
