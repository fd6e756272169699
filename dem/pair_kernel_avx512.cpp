// The full-list pair kernel for AVX-512 (compiled with -mavx512f -mavx512dq
// -mavx512vl -mavx512bw; run only when the CPU has them: pair_kernel.cpp checks).
#if !defined(__AVX512F__) || !defined(__AVX512DQ__)
#error "pair_kernel_avx512.cpp needs -mavx512f -mavx512dq"
#endif
#define CVD_DEM_KERNEL_VARIANT pair_kernel_avx512
#define CVD_DEM_WALL_VARIANT wall_kernel_avx512
#define CVD_DEM_INITIAL_VARIANT initial_integrate_avx512
#define CVD_DEM_FINAL_VARIANT final_integrate_avx512
#include "dem/pair_kernel_body.hpp"
