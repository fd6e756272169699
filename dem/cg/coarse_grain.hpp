#pragma once
// Coarse-grained fields of one snapshot at a set of sample points
// (docs/model.md §6). Compression positive, mg/d^2.
//
//   contact stress   sigma_ab(r) = sum_c f_a b_b psi_c(r)       (kernel.hpp line term)
//   density          rho(r)      = sum_i m_i phi(r - x_i)
//   kinetic stress   sigma^k_ab  = sum_i m_i v_a v_b phi - p_a p_b / rho,  p = sum_i m_i v_i phi
//
// The contact stress is kept as the full tensor: its symmetric part is the
// reported stress, its antisymmetric part a diagnostic (zero when every
// particle is in torque balance and the contacts are central).
#include <array>
#include <cstddef>
#include <functional>
#include <vector>

#include "dem/cg/kernel.hpp"
#include "dem/cg/samples.hpp"
#include "dem/cg/sources.hpp"
#include "dem/snapshot.hpp"

namespace cvd::cg {

using Sym6 = std::array<double, 6>;  // xx, yy, zz, xy, xz, yz

// The builds of the contact loop (contact_scatter.hpp): portable, AVX2 + FMA
// and AVX-512, the same numbers to round-off; `automatic` takes the widest
// this CPU runs.
enum class CgRoute { automatic, portable, avx2, avx512 };
bool cg_route_available(CgRoute r);  // compiled in and supported by this CPU
CgRoute resolve_cg_route(CgRoute r);  // automatic -> the widest available; throws if r is unavailable
const char* cg_route_name(CgRoute r);

struct CgOptions {
  double omega = 1;
  double cutoff = 3;
  bool kinetic = false;
  bool density = false;
  bool wall_contacts = true;
  int threads = 0;  // 0 = all cores
  // Optional: called now and then with the fraction of the contact stress
  // done (tiles finished / tiles), from one thread only (progress display).
  std::function<void(double)> on_fraction;
  // Which build of the contact loop runs (portable: the benchmark's peer
  // and the tests' reference).
  CgRoute route = CgRoute::automatic;
};

struct Fields {
  std::size_t n = 0;
  std::vector<double> contact;  // 9 per point, row-major (a, b)
  std::vector<double> kinetic;  // 6 per point (Sym6 order), empty unless asked
  std::vector<double> density;  // 1 per point, empty unless asked

  // Reported stress: symmetric part of the contact stress plus the kinetic term.
  Sym6 stress(std::size_t i) const;
  // (sigma - sigma^T)/2: the yz, xz, xy components (the axial vector's order).
  std::array<double, 3> antisymmetric(std::size_t i) const;
};

Fields coarse_grain(const std::vector<Segment>& contacts, const std::vector<ParticleSource>& particles,
                    const Samples& samples, const CgOptions& opt);

Fields coarse_grain(const dem::Snapshot& snapshot, const Samples& samples, const CgOptions& opt);

// The engine's row form of the line term (kernel.hpp's line_weights_row as
// the contact loop's build `route` runs it), for tests that hold it against
// the point form.
void engine_line_weights_row(const Kernel& k, const Vec3& p0, const Vec3& step, int count, const Branch& br,
                             double* w, CgRoute route = CgRoute::automatic);

// final - initial, for every array both hold (docs/model.md §5).
Fields response(const Fields& final_state, const Fields& initial_state);

}  // namespace cvd::cg
