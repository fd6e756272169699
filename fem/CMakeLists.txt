# Finite-element elastic box (deal.II). Only its typed config so far.
add_library(cvd_fem INTERFACE)
target_include_directories(cvd_fem INTERFACE ${CVD_INCLUDE_ROOT})
