// The full-list pair kernel for the baseline instruction set (any CPU).
#define CVD_DEM_KERNEL_VARIANT pair_kernel_portable
#include "dem/pair_kernel_body.hpp"
