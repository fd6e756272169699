# Discrete-element engine. Sources are listed explicitly.
add_library(cvd_dem STATIC
  derived.cpp
  packing.cpp
  vacancies.cpp
  size_dispersity.cpp
  neighbour_list.cpp
  forces.cpp
  pair_kernel.cpp
  pair_kernel_portable.cpp
  engine.cpp
  thread_picker.cpp
  lammps_deck.cpp
  lammps_dump.cpp
  protocol.cpp
  load_ramp.cpp
  dem_output.cpp
  vtk_xml_file.cpp
  checkpoint.cpp
  snapshot_io.cpp
  cg/grid.cpp
)
target_include_directories(cvd_dem PUBLIC ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_dem PUBLIC cvd_common OpenMP::OpenMP_CXX fmt::fmt
                      PRIVATE nlohmann_json::nlohmann_json VTK::CommonCore VTK::CommonDataModel VTK::IOXML cvd_warnings)
# The force and integration loops: no FMA contraction (the same rounding as
# LAMMPS' separate multiply and add), and sqrt without errno so that the pair
# loop vectorises. These files include neither Eigen nor deal.II.
set(_dem_hot_flags -fno-math-errno -ffp-contract=off)
set_source_files_properties(forces.cpp engine.cpp neighbour_list.cpp pair_kernel.cpp
                            pair_kernel_portable.cpp
                            PROPERTIES COMPILE_OPTIONS "${_dem_hot_flags}")
# The diameters' draw: the same bits on every platform (no contraction).
set_source_files_properties(size_dispersity.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# The pair kernel (pair_kernel_body.hpp) is built for the baseline
# instruction set, for AVX2 + FMA and for AVX-512, and picked at run time by what the CPU
# has (pair_kernel.cpp), so that one binary runs anywhere. The flags are
# explicit (no -march=native); GCC's generic tuning turns gathers into
# scalar emulation (slower than scalar code here), hence -mtune-ctrl.
set(_dem_gather_tune "")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(_dem_gather_tune -mtune-ctrl=use_gather_2parts,use_gather_4parts,use_gather)
endif()
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  if(CVD_DEM_AVX2)
    # -fno-trapping-math: see pair_kernel.hpp (the lane loop's selects).
    target_sources(cvd_dem PRIVATE pair_kernel_avx2.cpp)
    set_source_files_properties(pair_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS
      "${_dem_hot_flags};-fno-trapping-math;-mavx2;-mfma;${_dem_gather_tune}")
    target_compile_definitions(cvd_dem PRIVATE CVD_DEM_AVX2_VARIANT=1)
  endif()
  if(CVD_DEM_AVX512)
    target_sources(cvd_dem PRIVATE pair_kernel_avx512.cpp)
    set_source_files_properties(pair_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS
      "${_dem_hot_flags};-mavx512f;-mavx512dq;-mavx512vl;-mavx512bw;-mprefer-vector-width=512;${_dem_gather_tune}")
    target_compile_definitions(cvd_dem PRIVATE CVD_DEM_AVX512_VARIANT=1)
  endif()
endif()

add_subdirectory(cg)
add_subdirectory(static)

# The DEM stage as one step (dem_stage.hpp): every route and start, above
# the dynamics of cvd_dem and the static routes of cvd_static.
add_library(cvd_dem_stage STATIC dem_stage.cpp)
target_include_directories(cvd_dem_stage PUBLIC ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_dem_stage PUBLIC cvd_static PRIVATE fmt::fmt cvd_warnings)
