#pragma once
// The contact-stress loop (scatter.hpp with kernel.hpp's row form), built
// three times: portable, for AVX2 + FMA (contact_scatter_avx2.cpp) and for
// AVX-512 (contact_scatter_avx512.cpp): the same source with other flags.
// coarse_grain picks a build at run time by what the CPU has (or the
// caller's CgRoute), so one binary is both fast and safe everywhere.
#include <functional>
#include <vector>

#include "dem/cg/kernel.hpp"
#include "dem/cg/samples.hpp"
#include "dem/cg/sources.hpp"

namespace cvd::cg::detail {

// out (9 per point, row-major tensor) += sum over contacts of f_a b_b psi_c,
// and the row form alone (for tests), per build.
#define CVD_CG_DECLARE_VARIANT(suffix)                                                                          \
  void scatter_contacts_##suffix(const Samples& samples, const std::vector<Segment>& contacts, const Kernel& k, \
                                 std::vector<double>& out, int threads,                                        \
                                 const std::function<void(double)>& on_fraction);                              \
  void line_weights_row_##suffix(const Kernel& k, const Vec3& p0, const Vec3& step, int count, const Branch& br, \
                                 double* w);
CVD_CG_DECLARE_VARIANT(portable)
CVD_CG_DECLARE_VARIANT(avx2)
CVD_CG_DECLARE_VARIANT(avx512)
#undef CVD_CG_DECLARE_VARIANT

}  // namespace cvd::cg::detail
