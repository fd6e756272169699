# The Python reader of run directories (python/cvd_io), with the configured
# interpreter (Debian's python3 with numpy and VTK), on a run `cvd run` makes.
add_test(NAME python.cvd_io
         COMMAND ${CVD_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cvd_io_test.py $<TARGET_FILE:cvd>
                 ${CMAKE_CURRENT_BINARY_DIR}/cvd_io_run)
set_tests_properties(python.cvd_io PROPERTIES
                     ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python"
                     TIMEOUT 300 LABELS python)
