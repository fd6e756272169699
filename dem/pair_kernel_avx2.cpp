// The full-list pair kernel for AVX2 (compiled with -mavx2; run only when
// the CPU has it: pair_kernel.cpp checks).
#if !defined(__AVX2__)
#error "pair_kernel_avx2.cpp needs -mavx2"
#endif
#define CVD_DEM_KERNEL_VARIANT pair_kernel_avx2
#include "dem/pair_kernel_body.hpp"
