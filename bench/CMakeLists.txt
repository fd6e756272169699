# Benchmarks: one folder per module, each with its own CMakeLists.txt.
add_subdirectory(dem)
add_subdirectory(cg)
add_subdirectory(fem)
add_subdirectory(compare)
