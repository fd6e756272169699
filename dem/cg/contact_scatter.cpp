// Compiled once per build (see contact_scatter.hpp): here with the
// project's flags, and included by contact_scatter_avx2.cpp and
// contact_scatter_avx512.cpp with their flags, where kernel.hpp and
// scatter.hpp take their vector routes.
#include "dem/cg/contact_scatter.hpp"

#include "dem/cg/scatter.hpp"

#if defined(CVD_CG_AVX512)
#define CVD_CG_VARIANT(name) name##_avx512
#elif defined(CVD_CG_AVX2)
#define CVD_CG_VARIANT(name) name##_avx2
#else
#define CVD_CG_VARIANT(name) name##_portable
#endif

namespace cvd::cg::detail {

void CVD_CG_VARIANT(scatter_contacts)(const Samples& samples, const std::vector<Segment>& contacts, const Kernel& k,
                                      std::vector<double>& out, int threads,
                                      const std::function<void(double)>& on_fraction) {
  scatter<9>(
      samples, contacts, k.radius,
      [&k](const Segment& s, const Vec3& p0, const Vec3& step, int count, double* w) {
        line_weights_row(k, p0, step, count, s.branch, w);
      },
      out, threads, on_fraction);
}

void CVD_CG_VARIANT(line_weights_row)(const Kernel& k, const Vec3& p0, const Vec3& step, int count, const Branch& br,
                                      double* w) {
  line_weights_row(k, p0, step, count, br, w);
}

}  // namespace cvd::cg::detail
