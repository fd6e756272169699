# Fast routes to the static states (docs/static_routes.md): linear response of the
# contact network, beside the damped-dynamics reference of cvd_dem.
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
add_library(cvd_static STATIC
  linear_response.cpp
  linear_route.cpp
  near_contacts.cpp
  fire.cpp
  minimiser.cpp
  network_solver.cpp
  network_stiffness.cpp
  static_route.cpp
)
target_include_directories(cvd_static PUBLIC ${CVD_INCLUDE_ROOT})
target_include_directories(cvd_static SYSTEM PUBLIC ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(cvd_static PUBLIC cvd_dem Eigen3::Eigen ${CHOLMOD_LIBRARY} fmt::fmt
                      PRIVATE cvd_warnings)
