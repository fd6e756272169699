# DEM throughput: cvd's engine alone (dem_throughput) and side by side with
# LAMMPS (run_vs_lammps.sh, which builds the same scene for both codes).
add_executable(dem_throughput dem_throughput.cpp)
target_link_libraries(dem_throughput PRIVATE cvd_dem cvd_scene cvd_warnings)
set_target_properties(dem_throughput PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
