# FEM suite. materials/grading tests need no deal.II; the solver tests run
# small boxes in-process (one MPI rank, MpiSession in main); the MPI test
# runs `cvd fem` under mpirun.
add_executable(cvd_fem_tests
  main.cpp
  materials_test.cpp
  grading_test.cpp
  homogeneous_test.cpp
  reaction_test.cpp
  boussinesq_convergence_test.cpp
  mixed_test.cpp
  vtu_output_test.cpp
  constants_fit_test.cpp
  resolve_test.cpp
  kernel_averaging_test.cpp
  accuracy_test.cpp
  mesh_count_test.cpp
)
target_link_libraries(cvd_fem_tests PRIVATE cvd_fem cvd_scene cvd_dem cvd_compare GTest::gtest VTK::CommonCore VTK::CommonDataModel
                      VTK::IOXML cvd_warnings)
target_compile_definitions(cvd_fem_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_fem_tests cvd)
gtest_discover_tests(cvd_fem_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fem)

# `cvd fem` as a program (one and two ranks): no MPI in the test process
# itself, whose singleton environment would confuse a nested mpirun.
add_executable(cvd_fem_cli_tests mpi_test.cpp gmsh_child_test.cpp accuracy_cli_test.cpp)
target_link_libraries(cvd_fem_cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json cvd_warnings)
target_compile_definitions(cvd_fem_cli_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_fem_cli_tests cvd)
gtest_discover_tests(cvd_fem_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fem)
