// The AVX2 build of contact_scatter.cpp (compiled with -mavx2 -mfma;
// called only when the CPU has them).
#if !defined(__AVX2__) || !defined(__FMA__) || defined(__AVX512F__)
#error "contact_scatter_avx2.cpp needs -mavx2 -mfma and no AVX-512 flags"
#endif
#include "dem/cg/contact_scatter.cpp"
