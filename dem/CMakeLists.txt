# Discrete-element engine. Sources are listed explicitly.
add_library(cvd_dem STATIC
  derived.cpp
  snapshot_io.cpp
  cg/grid.cpp
)
target_include_directories(cvd_dem PUBLIC ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_dem PUBLIC OpenMP::OpenMP_CXX PRIVATE cvd_warnings)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cg/CMakeLists.txt)
  add_subdirectory(cg)
endif()
