# Finite-element elastic box (deal.II, p4est, Trilinos). The deal.II-heavy
# code is kept to a few translation units (elastic_box, mixed_solver, mesh, solution_vtu,
# grid_sampling);
# the physics of the materials and the mesh grading compile without it.
# deal.II's imported library targets (with the Trilinos/p4est/TBB link
# interface) are not defined by find_package itself; made global so the
# executables linking cvd_fem resolve them too.
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})
  set_target_properties(${DEAL_II_TARGET_RELEASE} PROPERTIES IMPORTED_GLOBAL TRUE)
endif()

# The parts without deal.II that the scene parser needs too (the materials,
# the formulation's choice, the mesh rule and its count, fem.accuracy).
add_library(cvd_fem_model STATIC
  materials.cpp
  formulation.cpp
  grading.cpp
  mesh_count.cpp
  accuracy_choice.cpp
)
target_include_directories(cvd_fem_model PUBLIC ${CVD_INCLUDE_ROOT})
target_link_libraries(cvd_fem_model PRIVATE cvd_warnings)

add_library(cvd_fem STATIC
  box_problem.cpp
  box_stage.cpp
  gmsh_mesh.cpp
  output.cpp
  mpi_session.cpp
  elastic_box.cpp
  mixed_solver.cpp
  mesh.cpp
  solution_vtu.cpp
  grid_sampling.cpp
  kernel_averaging.cpp
  linear_scaling.cpp
)
target_include_directories(cvd_fem PUBLIC ${CVD_INCLUDE_ROOT} ${PROJECT_BINARY_DIR}/generated)

# The gmsh template of the box, embedded in the binary (fem/box_geo.hpp).
file(READ ${PROJECT_SOURCE_DIR}/meshes/box.geo CVD_BOX_GEO)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/meshes/box.geo)
configure_file(box_geo.hpp.in ${PROJECT_BINARY_DIR}/generated/box_geo.hpp @ONLY)
# deal.II's include list holds /usr/include itself, which must not become -isystem.
set(CVD_DEAL_II_INCLUDES ${DEAL_II_INCLUDE_DIRS})
list(REMOVE_ITEM CVD_DEAL_II_INCLUDES /usr/include)
target_include_directories(cvd_fem SYSTEM PRIVATE ${CVD_DEAL_II_INCLUDES})
# deal.II's release library with its Trilinos, p4est and TBB link interface.
# The kernel average's FFT convolution and depth nodes are the comparison's
# (cvd_compare, compare/kernel_convolution.hpp).
target_link_libraries(cvd_fem PUBLIC cvd_common cvd_fem_model cvd_dem MPI::MPI_CXX PRIVATE cvd_process ${DEAL_II_TARGET_RELEASE}
                      cvd_cg cvd_compare fmt::fmt
                      nlohmann_json::nlohmann_json cvd_warnings)
