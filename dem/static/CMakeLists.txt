# Fast routes to the static states (docs/static_routes.md): linear response of the
# contact network, beside the damped-dynamics reference of cvd_dem.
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
target_link_libraries(cvd_static PUBLIC cvd_dem Eigen3::Eigen CHOLMOD::CHOLMOD fmt::fmt
                      PRIVATE cvd_warnings)
