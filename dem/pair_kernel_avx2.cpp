// The full-list pair kernel for AVX2 + FMA (compiled with -mavx2 -mfma
// -fno-trapping-math; run only when the CPU has them: pair_kernel.cpp checks).
#if !defined(__AVX2__) || !defined(__FMA__)
#error "pair_kernel_avx2.cpp needs -mavx2 -mfma"
#endif
#define CVD_DEM_KERNEL_VARIANT pair_kernel_avx2
#define CVD_DEM_WALL_VARIANT wall_kernel_avx2
#define CVD_DEM_INITIAL_VARIANT initial_integrate_avx2
#define CVD_DEM_FINAL_VARIANT final_integrate_avx2
#include "dem/pair_kernel_body.hpp"
