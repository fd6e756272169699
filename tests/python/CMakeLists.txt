# The Python reader of run directories (python/cvd_io), with the configured
# interpreter (Debian's python3 with numpy and VTK), on a run `cvd run` makes.
add_test(NAME python.cvd_io
         COMMAND ${CVD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cvd_io_test.py $<TARGET_FILE:cvd>
                 ${CMAKE_CURRENT_BINARY_DIR}/cvd_io_run)
set_tests_properties(python.cvd_io PROPERTIES
                     ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python"
                     TIMEOUT 300 LABELS python)

# The shared CSV reader against the C++ writer and strtod (digits, not tolerances).
add_executable(cvd_python_reader_tests csv_precision_test.cpp)
target_link_libraries(cvd_python_reader_tests PRIVATE cvd_compare fmt::fmt GTest::gtest_main cvd_warnings)
target_compile_definitions(cvd_python_reader_tests PRIVATE ${CVD_TEST_DEFINITIONS})
gtest_discover_tests(cvd_python_reader_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS python)
