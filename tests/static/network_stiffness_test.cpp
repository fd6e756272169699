// The assembled stiffness matrix of a small packing (network_stiffness.hpp)
// against finite differences of the DEM's own force routine
// (dem::compute_forces, the serial path of the engine's force call, LAMMPS
// gran/hooke/history with fix wall/gran), column by column over every
// translation and rotation of every particle.
//
// The packing: the 24 sites of a 2 x 2 x 3 FCC box, the spheres grown to
// radius 0.501 d and moved by up to 2e-4 d, so that every lattice neighbour
// overlaps by 1.3e-3 to 2.7e-3 d and every base and side-wall contact by
// 0.8e-3 to 1.2e-3 d (all far above the step h, none near opening), with
// random tangential histories inside the Coulomb cone, and one pair and one
// side-wall contact put at the cone (history beyond it, capped by a setup
// force call as LAMMPS does); mu = 1. Damping is off: at rest only the
// springs count, and the finite-difference velocities v = h/dt then only
// advance the histories, s += v_t dt, as the integrator would for that
// displacement. A second packing is the same box settled under gravity by
// the engine: realistic overlaps (4e-7 to 1e-5 d), all contacts sticking.
//
// A sliding contact has no derivative: its force follows the cap on one
// side of the kink and the spring on the other. Each column that moves one
// is differenced one-sidedly on both sides and compared with the consistent
// tangent (ContactState::slip) on the sliding side and with the sticking
// stiffness on the other.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <random>

#include "app/scene.hpp"
#include "dem/engine.hpp"
#include "dem/forces.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/packing.hpp"
#include "dem/static/network_stiffness.hpp"

using namespace cvd::dem;
using cvd::Vec3;

namespace {

constexpr double kn = 1e5, kt = 1e5, mu = 1.0;

struct Packing {
  ForceField ff;
  Particles p;
  NeighbourList nl{0.3, 1};
  long n = 0;
  // The contacts of the standing state as the stiffness sees them, and which
  // of them are at the Coulomb limit.
  std::vector<NetworkContact> contacts;
  std::vector<char> sliding;
  long pair_contacts = 0, base_contacts = 0, side_contacts = 0;
  double min_overlap = INFINITY;
};

Vec3 unit(const Vec3& v) { return stiffness::scale(1.0 / std::sqrt(stiffness::dot(v, v)), v); }

// The standing state of one contact from the DEM kernel's force on i at rest
// (a setup evaluation: the history is neither advanced nor projected).
stiffness::ContactState standing(const law::Params& lp, const Vec3& branch, double ri, double rj,
                                 double meff, const double* shear, bool wall) {
  const law::Geometry g = law::make_geometry(branch[0], branch[1], branch[2]);
  double s[3] = {shear[0], shear[1], shear[2]};
  const law::Result r = law::evaluate(lp, g, ri + rj, meff, 0, 0, 0, 0, 0, 0, s, false);
  const Vec3 f{r.fx, r.fy, r.fz};
  stiffness::ContactState c;
  c.n = unit(branch);
  c.r = g.r;
  c.f_normal = stiffness::dot(f, c.n);
  c.f_tangential = stiffness::project(c.n, f);
  c.ri = ri;
  c.rj = rj;
  c.kn = lp.kn;
  c.kt = lp.kt;
  c.wall = wall;
  return c;
}

// The contact list of the standing state as the stiffness sees it, from
// the DEM kernel; `pair_slides(i, j)` and `wall_slides(w, i)` say which
// contacts are at the Coulomb limit (in list order, each asked once).
template <class PairSlides, class WallSlides>
void collect_contacts(Packing& k, PairSlides pair_slides, WallSlides wall_slides) {
  const PairList& pl = k.nl.pairs();
  const auto pr = [&](long i) { return Vec3{k.p.x[i], k.p.y[i], k.p.z[i]}; };
  const auto add = [&](NetworkContact nc, bool slides, double overlap) {
    if (slides) nc.state.slip = unit(stiffness::scale(-1.0, nc.state.f_tangential));
    k.contacts.push_back(nc);
    k.sliding.push_back(slides);
    k.min_overlap = std::min(k.min_overlap, overlap);
  };
  for (int i = 0; i < k.n; ++i)
    for (int e = pl.offset[i]; e < pl.offset[i + 1]; ++e) {
      const int j = pl.j[e];
      const Vec3 d = stiffness::sub(pr(i), pr(j));
      const double overlap = k.p.radius[i] + k.p.radius[j] - std::sqrt(stiffness::dot(d, d));
      if (overlap <= 0) continue;
      add({standing(k.ff.pair, d, k.p.radius[i], k.p.radius[j], law::effective_mass(k.p.mass[i], k.p.mass[j]),
                    &pl.shear[3 * e], false),
           i, j},
          pair_slides(i, j), overlap);
      ++k.pair_contacts;
    }
  for (int w = 0; w < wall_count; ++w)
    for (int i : k.nl.walls()[w].near) {
      const auto d = wall_offset(k.ff.planes[w], k.p.x[i], k.p.y[i], k.p.z[i]);
      const double overlap = k.p.radius[i] - std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (overlap <= 0) continue;
      add({standing(k.ff.wall[w], {d[0], d[1], d[2]}, k.p.radius[i], 0.0, k.p.mass[i],
                    &k.nl.walls()[w].shear[3 * static_cast<std::size_t>(i)], true),
           i, -1},
          wall_slides(w, i), overlap);
      ++(w == 0 ? k.base_contacts : k.side_contacts);
    }
}

// The config of the tests: the given scene with the springs of this file
// and no damping (at rest only the springs count, and the finite-difference
// velocities then only advance the histories).
DemConfig undamped(const std::string& scene) {
  auto config = cvd::app::parse_scene_string(scene, "<test>").dem;
  for (auto* l : {&config.contact, &config.wall[0], &config.wall[1], &config.wall[2], &config.wall[3],
                  &config.wall[4]}) {
    l->kn = kn;
    l->kt = kt;
    l->mu = mu;
    l->gamma_n = l->gamma_t = 0;
  }
  return config;
}

Packing make_packing() {
  const DemConfig config = undamped("[box]\nn = 2\nlayers = 3\n");
  Packing k;
  k.ff = make_force_field(config, config.protocol.dt);
  k.p = fcc_packing(config);
  k.n = static_cast<long>(k.p.size());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> shift(-2e-4, 2e-4), frac(0.1, 0.7);
  std::normal_distribution<double> g;
  for (long i = 0; i < k.n; ++i) {
    k.p.radius[i] = 0.501;
    k.p.x[i] += shift(rng);
    k.p.y[i] += shift(rng);
    k.p.z[i] += shift(rng);
  }
  k.nl.build(k.p, k.ff.planes);

  // Histories: a random tangential direction at a random fraction of the
  // cone; the chosen sliding contacts at 1.5 times the cone, for the setup
  // call to cap. The two sliding contacts share no particle.
  const auto history = [&](const Vec3& n, double fn, double fraction, double* s) {
    const Vec3 t = unit(stiffness::project(n, Vec3{g(rng), g(rng), g(rng)}));
    const Vec3 v = stiffness::scale(fraction * mu * fn / kt, t);
    s[0] = v[0], s[1] = v[1], s[2] = v[2];
  };
  PairList& pl = k.nl.pairs();
  const auto pr = [&](long i) { return Vec3{k.p.x[i], k.p.y[i], k.p.z[i]}; };
  int sliding_pair_i = -1, sliding_pair_j = -1;
  for (int i = 0; i < k.n; ++i)
    for (int e = pl.offset[i]; e < pl.offset[i + 1]; ++e) {
      const int j = pl.j[e];
      const Vec3 d = stiffness::sub(pr(i), pr(j));
      const double overlap = k.p.radius[i] + k.p.radius[j] - std::sqrt(stiffness::dot(d, d));
      if (overlap <= 0) continue;
      EXPECT_GT(overlap, 1e-3);
      // The first pair contact within the top layer slides.
      const bool slides = sliding_pair_i < 0 && k.p.z[i] > 1.5 && k.p.z[j] > 1.5;
      if (slides) sliding_pair_i = i, sliding_pair_j = j;
      history(unit(d), kn * overlap, slides ? 1.5 : frac(rng), &pl.shear[3 * e]);
    }
  bool side_slides = false;
  for (int w = 0; w < wall_count; ++w)
    for (int i : k.nl.walls()[w].near) {
      const auto d = wall_offset(k.ff.planes[w], k.p.x[i], k.p.y[i], k.p.z[i]);
      const double overlap = k.p.radius[i] - std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (overlap <= 0) continue;
      EXPECT_GT(overlap, 5e-4);
      const bool slides = !side_slides && w == 1 && i != sliding_pair_i && i != sliding_pair_j;
      side_slides |= slides;
      history(unit({d[0], d[1], d[2]}), kn * overlap, slides ? 1.5 : frac(rng),
              &k.nl.walls()[w].shear[3 * static_cast<std::size_t>(i)]);
    }
  // The setup force call (update = false) caps the histories beyond the cone.
  ForceScratch scratch;
  compute_forces(k.p, k.nl, k.ff, false, scratch);

  collect_contacts(k, [&](int i, int j) { return i == sliding_pair_i && j == sliding_pair_j; },
                   [&, side = false](int w, int i) mutable {
                     const bool slides = !side && w == 1 && i != sliding_pair_i && i != sliding_pair_j;
                     side |= slides;
                     return slides;
                   });
  return k;
}

// A 2 x 2 x 3 box settled under gravity by the engine (damped dynamics,
// mu = 1, 2e4 steps), then held at rest with the damping off: the overlaps
// gravity makes (4e-7 to 1.1e-5 d), every contact sticking.
Packing settled_packing() {
  const std::string scene = "[box]\nn = 2\nlayers = 3\n";
  const DemConfig damped = cvd::app::parse_scene_string(scene, "<test>").dem;
  Engine e(damped, fcc_packing(damped), 1);
  e.setup();
  for (int k = 0; k < 200 && !(e.kinetic_energy().total() < 1e-22 && e.max_force() < 1e-8); ++k) e.run(1000);
  EXPECT_LT(e.max_force(), 1e-8);
  const DemConfig config = undamped(scene);
  Packing k;
  k.ff = make_force_field(config, damped.protocol.dt);
  k.p = e.particles();
  k.n = static_cast<long>(k.p.size());
  for (auto* v : {&k.p.vx, &k.p.vy, &k.p.vz, &k.p.wx, &k.p.wy, &k.p.wz}) std::fill(v->begin(), v->end(), 0.0);
  k.nl = e.neighbours();
  ForceScratch scratch;
  compute_forces(k.p, k.nl, k.ff, false, scratch);
  const auto at_cone = [](const NetworkContact& c) {
    return std::sqrt(stiffness::dot(c.state.f_tangential, c.state.f_tangential)) >= mu * c.state.f_normal * (1 - 1e-9);
  };
  collect_contacts(k, [](int, int) { return false; }, [](int, int) { return false; });
  for (std::size_t c = 0; c < k.contacts.size(); ++c) k.sliding[c] = at_cone(k.contacts[c]);
  for (std::size_t c = 0; c < k.contacts.size(); ++c)
    if (k.sliding[c]) k.contacts[c].state.slip = unit(stiffness::scale(-1.0, k.contacts[c].state.f_tangential));
  return k;
}

// Forces and torques of the DEM force routine with unknown `dof` (6 p + k)
// moved by h, as one integrator step would: a translation moves the centre
// and gives the velocity h/dt, a rotation gives the spin h/dt.
Eigen::VectorXd dem_forces(const Packing& k, long dof, double h) {
  Particles p = k.p;
  NeighbourList nl = k.nl;  // the standing histories, advanced by this call only
  const double dt = k.ff.pair.dt;
  const long i = dof / 6;
  const int a = static_cast<int>(dof % 6);
  if (h != 0) {
    double* x[3] = {&p.x[i], &p.y[i], &p.z[i]};
    double* v[3] = {&p.vx[i], &p.vy[i], &p.vz[i]};
    double* w[3] = {&p.wx[i], &p.wy[i], &p.wz[i]};
    if (a < 3) {
      // The displacement as the addition realises it (h itself for the
      // power-of-two steps used here), which the history then follows.
      const double moved = (*x[a] + h) - *x[a];
      *x[a] += h;
      *v[a] = moved / dt;
    } else {
      *w[a - 3] = h / dt;
    }
  }
  ForceScratch scratch;
  compute_forces(p, nl, k.ff, true, scratch);
  Eigen::VectorXd f(6 * k.n);
  for (long q = 0; q < k.n; ++q) {
    const double out[6] = {p.fx[q], p.fy[q], p.fz[q], p.tx[q], p.ty[q], p.tz[q]};
    for (int c = 0; c < 6; ++c) f[6 * q + c] = out[c];
  }
  return f;
}

// Which side of a sliding contact's kink a unit step of unknown `dof`
// takes: the trial tangential force grows by k_t (ds . slip) while the cap
// mu F_n grows by mu dF_n, dF_n = -k_n (n . du) (du = du_i - du_j); the
// contact slides for +h when the first outruns the second.
struct SlideSide {
  double drive = 0;    // k_t ds.slip - mu dF_n: > 0 slides for +h, < 0 for -h
  double dfn = 0;      // dF_n for the unit step
};
SlideSide slide_side(const NetworkContact& nc, long dof) {
  const auto& c = nc.state;
  Vec3 du{0, 0, 0}, spin{0, 0, 0};
  const int a = static_cast<int>(dof % 6);
  const long p = dof / 6;
  const double sign = p == nc.i ? 1.0 : -1.0;
  const double radius = p == nc.i ? c.ri : c.rj;
  if (a < 3)
    du[a] = sign;
  else
    spin[a - 3] = radius;
  const Vec3 ds = stiffness::sub(stiffness::project(c.n, du), stiffness::cross(spin, c.n));
  SlideSide s;
  s.dfn = -c.kn * stiffness::dot(c.n, du);
  s.drive = c.kt * stiffness::dot(ds, c.slip) - mu * s.dfn;
  return s;
}

// The part of a sliding contact's derivative that the consistent tangent
// leaves out to keep K symmetric: its force stays mu F_n along the slip, so
// it grows by mu dF_n along F_t (force on i), with the matching torques.
void add_cap_coupling(const NetworkContact& nc, double dfn, Eigen::VectorXd& df) {
  const auto& c = nc.state;
  const Vec3 f = stiffness::scale(mu * dfn, unit(c.f_tangential));
  const Vec3 lever = stiffness::cross(c.n, f);
  for (int a = 0; a < 3; ++a) {
    df[6 * nc.i + a] += f[a];
    df[6 * nc.i + 3 + a] -= c.ri * lever[a];
    if (nc.j >= 0) {
      df[6 * nc.j + a] -= f[a];
      df[6 * nc.j + 3 + a] -= c.rj * lever[a];
    }
  }
}

struct Misfit {
  double sticking = 0;  // largest |K + dF/du| over central columns
  double slide_side = 0, stick_side = 0;  // one-sided columns of the sliding contacts
  long central_columns = 0, one_sided_columns = 0;
  long near_edge_columns = 0;  // one-sided columns whose stick side is not checked
  double uncoupled = 0;        // slide side against K alone (without the cap's mu dF_n)
};

// Every column of K (with the sliding contacts' stiffness as given) against
// the DEM. `sticking_k` is K with every contact sticking (for the stick
// side of the kinks).
Misfit compare(const Packing& k, const Eigen::MatrixXd& kmat, const Eigen::MatrixXd& sticking_k,
               double h) {
  Misfit m;
  const Eigen::VectorXd f0 = dem_forces(k, 0, 0);
  for (long dof = 0; dof < 6 * k.n; ++dof) {
    const long p = dof / 6;
    long slider = -1;
    for (std::size_t c = 0; c < k.contacts.size(); ++c)
      if (k.sliding[c] && (k.contacts[c].i == p || k.contacts[c].j == p)) slider = static_cast<long>(c);
    const SlideSide side = slider >= 0 ? slide_side(k.contacts[slider], dof) : SlideSide{};
    if (slider < 0 || side.drive == 0) {
      // Smooth (or a twist that leaves the sliding contact as it is): central.
      const Eigen::VectorXd d = (dem_forces(k, dof, h) - dem_forces(k, dof, -h)) / (2 * h);
      m.sticking = std::max(m.sticking, (kmat.col(dof) + d).cwiseAbs().maxCoeff());
      ++m.central_columns;
      continue;
    }
    // At the kink: one-sided differences (third order) on each side. The
    // stencil reaches 3h, over which the history's length also grows at
    // second order, by k_t (3h)^2 / (2 |s|) for a unit column: where that is
    // more than a fifth of the first-order change the nominal stick side
    // slides too at this h, and only the slide side is checked.
    const auto& slider_state = k.contacts[slider].state;
    const double history = std::sqrt(stiffness::dot(slider_state.f_tangential, slider_state.f_tangential)) / kt;
    const bool near_edge = std::fabs(side.drive) < 5 * kt * 3 * h / (2 * history);
    const double sigma = side.drive > 0 ? 1.0 : -1.0;
    const auto one_sided = [&](double s) {
      return Eigen::VectorXd((-11 * f0 + 18 * dem_forces(k, dof, s * h) - 9 * dem_forces(k, dof, 2 * s * h) +
                              2 * dem_forces(k, dof, 3 * s * h)) / (6 * s * h));
    };
    Eigen::VectorXd coupling = Eigen::VectorXd::Zero(6 * k.n);
    add_cap_coupling(k.contacts[slider], side.dfn, coupling);
    const Eigen::VectorXd slide = one_sided(sigma);
    m.slide_side = std::max(m.slide_side, (kmat.col(dof) - coupling + slide).cwiseAbs().maxCoeff());
    m.uncoupled = std::max(m.uncoupled, (kmat.col(dof) + slide).cwiseAbs().maxCoeff());
    if (near_edge)
      ++m.near_edge_columns;
    else
      m.stick_side = std::max(m.stick_side, (sticking_k.col(dof) + one_sided(-sigma)).cwiseAbs().maxCoeff());
    ++m.one_sided_columns;
  }
  return m;
}

Eigen::MatrixXd dense(long n, const std::vector<NetworkContact>& contacts) {
  return Eigen::MatrixXd(network_stiffness(n, contacts));
}

std::vector<NetworkContact> all_sticking(std::vector<NetworkContact> c) {
  for (auto& x : c) x.state.slip = {0, 0, 0};
  return c;
}

// The step: a power of two, so that x + h, x + 2h, x + 3h are exact and
// the history follows the very displacement the positions make. What limits
// the differences is the overlap's round-off: R - r of two O(1) numbers is
// good to 2e-16 d, so every contact force to k_n 2e-16 = 2e-11 mg, which the
// stencils divide by h (central 1/(2h); one-sided weights 40/(6h)); and the
// truncation, h^2 f'''/6 for central differences (the springs are smooth on
// the scale of the overlaps, 1e-3 d) and h^3 f''''/4 for the one-sided ones
// (the cap turns F_t on the scale of the history, |s| = mu F_n/k_t ~ 2e-3 d).
// Measured over h = 2^-18 .. 2^-23: central 6e-6 .. 1.7e-4, one-sided
// 8e-3 .. 8e-4 mg/d, best at 2^-20 (1.5e-4).
constexpr double h = 0x1p-20;  // 9.5e-7 d
// The tolerance: 2e-8 k_n = 2e-3 mg/d, ten times the worst misfit measured
// at that step and five orders below the smallest term the check must see
// (the standing tangential forces' geometric terms, ~1e2 mg/d).
constexpr double tolerance = 2e-8 * kn;

}  // namespace

TEST(NetworkStiffness, PackingHasStickingSlidingAndWallContacts) {
  const Packing k = make_packing();
  EXPECT_EQ(k.n, 24);
  long sliding = 0;
  for (std::size_t c = 0; c < k.contacts.size(); ++c) {
    if (!k.sliding[c]) {
      const auto& s = k.contacts[c].state;
      EXPECT_LT(std::sqrt(stiffness::dot(s.f_tangential, s.f_tangential)), 0.71 * mu * s.f_normal);
      continue;
    }
    ++sliding;
    // Capped by the setup call: exactly at the cone.
    const auto& s = k.contacts[c].state;
    EXPECT_NEAR(std::sqrt(stiffness::dot(s.f_tangential, s.f_tangential)), mu * s.f_normal,
                1e-12 * s.f_normal);
  }
  EXPECT_EQ(sliding, 2);
  EXPECT_GT(k.pair_contacts, 60);
  EXPECT_EQ(k.base_contacts, 8);
  EXPECT_EQ(k.side_contacts, 24);  // 6 per side wall: the outer rows of every layer
  std::printf("packing: %ld spheres, %ld pair, %ld base, %ld side-wall contacts, %ld sliding\n", k.n,
              k.pair_contacts, k.base_contacts, k.side_contacts, sliding);
}

TEST(NetworkStiffness, EveryColumnMatchesFiniteDifferencesOfTheDemForces) {
  const Packing k = make_packing();
  const Eigen::MatrixXd kmat = dense(k.n, k.contacts);
  const Eigen::MatrixXd sticking = dense(k.n, all_sticking(k.contacts));
  const Misfit m = compare(k, kmat, sticking, h);
  std::printf("K vs DEM finite differences (h = %g): central columns %ld, max misfit %.3e mg/d (%.2e k_n); "
              "sliding contacts' columns %ld: slide side %.3e, stick side %.3e mg/d (%ld near the kink's edge: "
              "slide side only)\n",
              h, m.central_columns, m.sticking, m.sticking / kn, m.one_sided_columns, m.slide_side, m.stick_side,
              m.near_edge_columns);
  EXPECT_EQ(m.central_columns + m.one_sided_columns, 6 * k.n);
  EXPECT_EQ(m.one_sided_columns, 17);  // 12 of the sliding pair, 6 of the wall's less its twist
  EXPECT_LE(m.near_edge_columns, 2);
  // The cap's coupling to F_n, which K leaves out to stay symmetric, is a
  // real part of the DEM's sliding derivative: mu k_n per unit normal step.
  std::printf("slide side against K without the cap's coupling mu dF_n: %.3e mg/d\n", m.uncoupled);
  EXPECT_GT(m.uncoupled, 0.1 * mu * kn);
  EXPECT_LT(m.sticking, tolerance);
  EXPECT_LT(m.slide_side, tolerance);
  EXPECT_LT(m.stick_side, tolerance);
}

TEST(NetworkStiffness, TheCheckSeesEveryTermOfTheLaw) {
  // Each term of contact_stiffness.hpp dropped in turn: the comparison
  // above then misses by far more than its tolerance.
  const Packing k = make_packing();
  const Eigen::MatrixXd sticking = dense(k.n, all_sticking(k.contacts));
  const auto misfit_without = [&](auto drop) {
    auto c = k.contacts;
    for (auto& x : c) drop(x.state);
    const Misfit m = compare(k, dense(k.n, c), sticking, h);
    return std::max({m.sticking, m.slide_side, m.stick_side});
  };
  const double geometric_normal = misfit_without([](stiffness::ContactState& s) { s.f_normal = 0; });
  const double geometric_tangential =
      misfit_without([](stiffness::ContactState& s) { s.f_tangential = {0, 0, 0}; });
  // The linear route's choice for a sliding contact: no tangential stiffness.
  const double no_slip_tangent = misfit_without([](stiffness::ContactState& s) {
    if (stiffness::dot(s.slip, s.slip) > 0) s.kt = 0;
  });
  std::printf("misfit with a term dropped: k_n delta/r P du %.3e, standing F_t terms %.3e, "
              "sliding k_t (kt = 0) %.3e mg/d (tolerance %.1e)\n",
              geometric_normal, geometric_tangential, no_slip_tangent, tolerance);
  EXPECT_GT(geometric_normal, 1e4 * tolerance);
  EXPECT_GT(geometric_tangential, 1e3 * tolerance);
  EXPECT_GT(no_slip_tangent, 1e6 * tolerance);
}

TEST(NetworkStiffness, SettledPackingMatchesFiniteDifferencesOfTheDemForces) {
  // The same check on a packing as dynamics leaves it: contact forces of
  // 0.04-1 mg, so the geometric terms are small (f/r) and the step must stay
  // far below the weakest overlap.
  const Packing k = settled_packing();
  long sliding = 0;
  for (char c : k.sliding) sliding += c;
  // The step: a tenth of the weakest overlap or less, so no contact opens;
  // the round-off (k_n 2e-16 / 2h ~ 3e-4 mg/d) then dominates, and the
  // tolerance is 5e-8 k_n = 5e-3 mg/d, ten times that and still far below
  // the geometric normal term this packing holds (4 mg/d, measured).
  const double step = 0x1p-25;  // 3e-8 d
  const double settled_tolerance = 5e-8 * kn;
  ASSERT_GT(k.min_overlap, 10 * step);
  const Eigen::MatrixXd kmat = dense(k.n, k.contacts);
  const Misfit m = compare(k, kmat, dense(k.n, all_sticking(k.contacts)), step);
  auto bare = k.contacts;
  for (auto& c : bare) c.state.f_normal = 0;
  const Misfit without = compare(k, dense(k.n, bare), dense(k.n, all_sticking(bare)), step);
  std::printf("settled packing: %ld spheres, %ld pair, %ld base, %ld side-wall contacts (%ld sliding), overlaps from "
              "%.2e d; K vs DEM (h = %.2g): %.3e mg/d, %.3e without k_n delta/r P du\n",
              k.n, k.pair_contacts, k.base_contacts, k.side_contacts, sliding, k.min_overlap, step, m.sticking,
              without.sticking);
  EXPECT_EQ(k.pair_contacts, 67);
  EXPECT_GT(k.base_contacts + k.side_contacts, 12);
  EXPECT_LT(m.sticking, settled_tolerance);
  EXPECT_GT(without.sticking, 100 * settled_tolerance);
}
