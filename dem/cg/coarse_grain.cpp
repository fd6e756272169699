#include "dem/cg/coarse_grain.hpp"

#include <stdexcept>

#include "dem/cg/kernel.hpp"
#include "dem/cg/contact_scatter.hpp"
#include "dem/cg/scatter.hpp"

namespace cvd::cg {

Sym6 Fields::stress(std::size_t i) const {
  const double* s = contact.data() + 9 * i;
  Sym6 out{s[0], s[4], s[8], 0.5 * (s[1] + s[3]), 0.5 * (s[2] + s[6]), 0.5 * (s[5] + s[7])};
  if (!kinetic.empty())
    for (int c = 0; c < 6; ++c) out[c] += kinetic[6 * i + c];
  return out;
}

std::array<double, 3> Fields::antisymmetric(std::size_t i) const {
  const double* s = contact.data() + 9 * i;
  return {0.5 * (s[5] - s[7]), 0.5 * (s[6] - s[2]), 0.5 * (s[1] - s[3])};
}

Fields coarse_grain(const std::vector<Segment>& contacts, const std::vector<ParticleSource>& particles,
                    const Samples& samples, const CgOptions& opt) {
  const Kernel k = make_kernel(opt.omega, opt.cutoff);
  Fields f;
  f.n = samples.size();
  f.contact.assign(9 * f.n, 0.0);
#if defined(CVD_CG_AVX512_VARIANT)
  if (opt.vector_route && detail::avx512_route_available())
    detail::scatter_contacts_avx512(samples, contacts, k, f.contact, opt.threads, opt.on_fraction);
  else
#endif
    detail::scatter_contacts_portable(samples, contacts, k, f.contact, opt.threads, opt.on_fraction);
  if (opt.kinetic || opt.density) {
    std::vector<double> q(10 * f.n, 0.0);
    detail::scatter<10>(
        samples, particles, k.radius,
        detail::per_point([&k](const ParticleSource&, const Point& p) { return point_weight(k, p); }), q,
        opt.threads);
    if (opt.density) {
      f.density.resize(f.n);
      for (std::size_t i = 0; i < f.n; ++i) f.density[i] = q[10 * i];
    }
    if (opt.kinetic) {
      f.kinetic.assign(6 * f.n, 0.0);
      static constexpr int a_of[6] = {0, 1, 2, 0, 0, 1}, b_of[6] = {0, 1, 2, 1, 2, 2};
      for (std::size_t i = 0; i < f.n; ++i) {
        const double* v = q.data() + 10 * i;
        const double rho = v[0];
        for (int c = 0; c < 6; ++c)
          f.kinetic[6 * i + c] = v[4 + c] - (rho > 0 ? v[1 + a_of[c]] * v[1 + b_of[c]] / rho : 0.0);
      }
    }
  }
  return f;
}

Fields coarse_grain(const dem::Snapshot& snapshot, const Samples& samples, const CgOptions& opt) {
  return coarse_grain(contact_segments(snapshot, opt.wall_contacts),
                      opt.kinetic || opt.density ? particle_sources(snapshot) : std::vector<ParticleSource>{},
                      samples, opt);
}

void engine_line_weights_row(const Kernel& k, const Vec3& p0, const Vec3& step, int count, const Branch& br,
                             double* w, bool vector_route) {
#if defined(CVD_CG_AVX512_VARIANT)
  if (vector_route && detail::avx512_route_available())
    return detail::line_weights_row_avx512(k, p0, step, count, br, w);
#endif
  (void)vector_route;
  detail::line_weights_row_portable(k, p0, step, count, br, w);
}

bool engine_row_is_vectorised() { return detail::avx512_route_available(); }

Fields response(const Fields& fin, const Fields& ini) {
  if (fin.n != ini.n) throw std::invalid_argument("response: fields on different point sets");
  auto diff = [](const std::vector<double>& a, const std::vector<double>& b) {
    std::vector<double> d;
    if (a.size() != b.size()) return d;
    d.resize(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
    return d;
  };
  Fields r;
  r.n = fin.n;
  r.contact = diff(fin.contact, ini.contact);
  r.kinetic = diff(fin.kinetic, ini.kinetic);
  r.density = diff(fin.density, ini.density);
  return r;
}

}  // namespace cvd::cg
