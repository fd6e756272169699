#pragma once
// The contact-stress loop (scatter.hpp with kernel.hpp's row form), built
// twice: portable, and for AVX-512 (contact_scatter_avx512.cpp: the same
// source with -mavx512f -mavx512dq -mavx2 -mfma). coarse_grain picks the
// AVX-512 build at run time when the CPU has it (and the caller did not ask
// for the portable one), so one binary is both fast and safe everywhere.
#include <functional>
#include <vector>

#include "dem/cg/kernel.hpp"
#include "dem/cg/samples.hpp"
#include "dem/cg/sources.hpp"

namespace cvd::cg::detail {

// out (9 per point, row-major tensor) += sum over contacts of f_a b_b psi_c.
void scatter_contacts_portable(const Samples& samples, const std::vector<Segment>& contacts, const Kernel& k,
                               std::vector<double>& out, int threads, const std::function<void(double)>& on_fraction);
// The row form alone, for tests.
void line_weights_row_portable(const Kernel& k, const Vec3& p0, const Vec3& step, int count, const Branch& br,
                               double* w);

#if defined(CVD_CG_AVX512_VARIANT)
void scatter_contacts_avx512(const Samples& samples, const std::vector<Segment>& contacts, const Kernel& k,
                             std::vector<double>& out, int threads, const std::function<void(double)>& on_fraction);
void line_weights_row_avx512(const Kernel& k, const Vec3& p0, const Vec3& step, int count, const Branch& br,
                             double* w);
#endif

// Whether this build holds the AVX-512 variant and the CPU runs it.
bool avx512_route_available();

}  // namespace cvd::cg::detail
