add_executable(cvd_cg_bench cg_bench.cpp)
target_include_directories(cvd_cg_bench PRIVATE ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_cg_bench PRIVATE cvd_cg cvd_warnings)
