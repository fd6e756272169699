# The installed binary on its own: `cmake --install` to a temporary prefix,
# then the demo and `cvd run` with the source and build trees hidden.
add_test(NAME install.demo_without_sources
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install_demo_test.sh ${CMAKE_COMMAND}
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install.demo_without_sources PROPERTIES TIMEOUT 900 LABELS install)
