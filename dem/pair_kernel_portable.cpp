// The full-list pair kernel for the baseline instruction set (any CPU).
#define CVD_DEM_KERNEL_VARIANT pair_kernel_portable
#define CVD_DEM_INITIAL_VARIANT initial_integrate_portable
#define CVD_DEM_FINAL_VARIANT final_integrate_portable
#include "dem/pair_kernel_body.hpp"
