# Coarse-graining (docs/model.md §6). grid.cpp is compiled into cvd_dem (the
# FEM samples the same grids); cvd_cg links it from there.
add_library(cvd_cg STATIC
  kernel.cpp
  samples.cpp
  sources.cpp
  coarse_grain.cpp
  contact_scatter.cpp
  wall_force.cpp
  cg_output.cpp
  profile.cpp
  cg_stage.cpp
)
target_include_directories(cvd_cg PUBLIC ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_cg PUBLIC cvd_dem OpenMP::OpenMP_CXX
                      PRIVATE fmt::fmt VTK::CommonCore VTK::CommonDataModel VTK::IOXML cvd_warnings)

# The hot loop (kernel.hpp's row form, scatter.hpp) lives in
# contact_scatter.cpp, built three times: portable, with AVX2 + FMA flags as
# contact_scatter_avx2.cpp and with AVX-512 flags as
# contact_scatter_avx512.cpp; coarse_grain.cpp calls a vector build only
# when the CPU has its instructions (run-time check): one binary, fast and
# safe on any x86-64. The flags are explicit (no -march=native: ccache-safe)
# and apply to these files only, never to deal.II or Eigen code (alignment ABI).
# -fno-math-errno lets sqrt vectorise (errno is never read).
option(CVD_CG_AVX512 "Build the AVX-512 variant of the coarse-graining loop (run-time dispatch)" ON)
option(CVD_CG_AVX2 "Build the AVX2 variant of the coarse-graining loop (run-time dispatch)" ON)
set_source_files_properties(contact_scatter.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
if(CVD_CG_AVX2 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(cvd_cg PRIVATE contact_scatter_avx2.cpp)
  set_source_files_properties(contact_scatter_avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2;-mfma;-fno-math-errno")
  target_compile_definitions(cvd_cg PRIVATE CVD_CG_AVX2_VARIANT=1)
endif()
if(CVD_CG_AVX512 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(cvd_cg PRIVATE contact_scatter_avx512.cpp)
  set_source_files_properties(contact_scatter_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx2;-mfma;-fno-math-errno")
  target_compile_definitions(cvd_cg PRIVATE CVD_CG_AVX512_VARIANT=1)
endif()
