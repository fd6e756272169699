#include "dem/cg/coarse_grain.hpp"

#include <stdexcept>
#include <string>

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
  switch (resolve_cg_route(opt.route)) {
#if defined(CVD_CG_AVX512_VARIANT)
    case CgRoute::avx512:
      detail::scatter_contacts_avx512(samples, contacts, k, f.contact, opt.threads, opt.on_fraction);
      break;
#endif
#if defined(CVD_CG_AVX2_VARIANT)
    case CgRoute::avx2:
      detail::scatter_contacts_avx2(samples, contacts, k, f.contact, opt.threads, opt.on_fraction);
      break;
#endif
    default:
      detail::scatter_contacts_portable(samples, contacts, k, f.contact, opt.threads, opt.on_fraction);
  }
  if (opt.kinetic || opt.density) {
    std::vector<double> q(10 * f.n, 0.0);
    detail::scatter<10>(
        samples, particles, k.radius,
        detail::per_point([&k](const ParticleSource&, const Vec3& p) { return point_weight(k, p); }), q,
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

bool cg_route_available(CgRoute r) {
  switch (r) {
    case CgRoute::automatic:
    case CgRoute::portable:
      return true;
    case CgRoute::avx2:
#if defined(CVD_CG_AVX2_VARIANT)
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
      return false;
#endif
    case CgRoute::avx512:
#if defined(CVD_CG_AVX512_VARIANT)
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
#else
      return false;
#endif
  }
  return false;
}

CgRoute resolve_cg_route(CgRoute r) {
  if (r != CgRoute::automatic) {
    if (!cg_route_available(r))
      throw std::invalid_argument(std::string("coarse-graining route ") + cg_route_name(r) +
                                  " is not built or not supported by this CPU");
    return r;
  }
  for (CgRoute best : {CgRoute::avx512, CgRoute::avx2})
    if (cg_route_available(best)) return best;
  return CgRoute::portable;
}

const char* cg_route_name(CgRoute r) {
  switch (r) {
    case CgRoute::automatic: return "automatic";
    case CgRoute::portable: return "portable";
    case CgRoute::avx2: return "avx2";
    case CgRoute::avx512: return "avx512";
  }
  return "?";
}

void engine_line_weights_row(const Kernel& k, const Vec3& p0, const Vec3& step, int count, const Branch& br,
                             double* w, CgRoute route) {
  switch (resolve_cg_route(route)) {
#if defined(CVD_CG_AVX512_VARIANT)
    case CgRoute::avx512: return detail::line_weights_row_avx512(k, p0, step, count, br, w);
#endif
#if defined(CVD_CG_AVX2_VARIANT)
    case CgRoute::avx2: return detail::line_weights_row_avx2(k, p0, step, count, br, w);
#endif
    default: detail::line_weights_row_portable(k, p0, step, count, br, w);
  }
}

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
