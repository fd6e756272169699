# Analytic references, metrics, comparison and report. Only its typed config so far.
add_library(cvd_compare INTERFACE)
target_include_directories(cvd_compare INTERFACE ${CVD_INCLUDE_ROOT})
