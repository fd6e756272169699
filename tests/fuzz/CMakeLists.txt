# The fuzz suite (label fuzz; docs/fuzz.md): mutated inputs fed to the
# commands, each case checked for exit 0/1/2, a file named in an exit 2 and
# nothing half-written. The seed run it mutates is made once by the fixture
# fuzz.seed_run.
add_executable(cvd_fuzz_tests main.cpp fuzz_test.cpp reader_fuzz_test.cpp)
target_link_libraries(cvd_fuzz_tests PRIVATE cvd_scene cvd_dem cvd_compare GTest::gtest cvd_warnings)
target_compile_definitions(cvd_fuzz_tests PRIVATE ${CVD_TEST_DEFINITIONS})
add_dependencies(cvd_fuzz_tests cvd)
set(CVD_FUZZ_SEED_RUN ${CMAKE_CURRENT_BINARY_DIR}/seed_run)
add_test(NAME fuzz.seed_run COMMAND cvd_fuzz_tests --prepare ${CVD_FUZZ_SEED_RUN})
set_tests_properties(fuzz.seed_run PROPERTIES FIXTURES_SETUP cvd_fuzz_seed LABELS fuzz TIMEOUT 300)
gtest_discover_tests(cvd_fuzz_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS fuzz FIXTURES_REQUIRED cvd_fuzz_seed TIMEOUT 600
                                ENVIRONMENT CVD_FUZZ_SEED_RUN=${CVD_FUZZ_SEED_RUN})
