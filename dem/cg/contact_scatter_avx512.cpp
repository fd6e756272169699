// The AVX-512 build of contact_scatter.cpp (compiled with -mavx512f
// -mavx512dq -mavx2 -mfma; called only when the CPU has them).
#if !defined(__AVX512F__) || !defined(__AVX512DQ__)
#error "contact_scatter_avx512.cpp needs -mavx512f -mavx512dq"
#endif
#include "dem/cg/contact_scatter.cpp"
