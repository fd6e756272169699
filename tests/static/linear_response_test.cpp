// The linear-response route against the damped-dynamics reference on a small
// box: the same settled state, the same small load, the same static answer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "app/scene.hpp"
#include "dem/engine.hpp"
#include "dem/packing.hpp"
#include "dem/protocol.hpp"
#include "dem/static/linear_response.hpp"

using cvd::Vec3;

using namespace cvd::dem;

namespace {

DemConfig scene(const std::string& toml) { return cvd::app::parse_scene_string(toml, "<test>").dem; }

const char* small_box = R"(
[box]
n = 3
layers = 4
[load]
force = 0.05
[dem]
settle_ke_tol = 1e-22
relax_ke_tol = 1e-22
force_tol = 1e-10
check_every = 500
max_steps = 3000000
)";

double wall_fz(const std::vector<WallContact>& w, int wall) {
  double s = 0;
  for (const auto& c : w)
    if (c.wall == wall) s += c.force[2];
  return s;
}

struct Comparison {
  double displacement_error;  // relative L2 over particles
  double base_force_error;    // relative L2 of the base contact force changes
  long changed = 0;           // contacts the active set opened or let slide
};

Comparison compare_routes(const std::string& toml, const LinearOptions& options = {}) {
  const DemConfig c = scene(toml);
  Engine e(c, fcc_packing(c), 1);  // 72 particles: one thread is fastest
  const auto loaded = loaded_particles(c.box, c.load.particles);
  const ProtocolResult dyn = run_protocol(e, c, loaded, {});

  std::vector<Vec3> load(dyn.initial.size(), Vec3{0, 0, 0});
  for (long p : loaded) load[p][2] = -c.load.force / static_cast<double>(loaded.size());
  const LinearResponse lin = linear_response(dyn.initial, c, load, options);
  EXPECT_LT(lin.residual, 1e-10);

  // The load is carried to the walls: the base takes all of it in a frictionless box
  // and most of it otherwise (the side walls take the rest through friction).
  double total = 0;
  for (int w = 0; w < wall_count; ++w) total += wall_fz(lin.wall_contacts, w);
  EXPECT_NEAR(total, c.load.force, 1e-9 * c.load.force);

  double num = 0, den = 0;
  for (std::size_t p = 0; p < dyn.initial.size(); ++p)
    for (int a = 0; a < 3; ++a) {
      const double u_dyn = dyn.final_state.position[p][a] - dyn.initial.position[p][a];
      num += std::pow(lin.displacement[p][a] - u_dyn, 2);
      den += u_dyn * u_dyn;
    }
  Comparison out{std::sqrt(num / den), 0};
  // Base contacts, matched by particle (each touches the base once).
  num = den = 0;
  std::vector<double> final_fz(dyn.initial.size(), 0.0);
  for (const auto& w : dyn.final_state.wall_contacts)
    if (w.wall == 0) final_fz[w.i] = w.force[2];
  for (std::size_t k = 0; k < dyn.initial.wall_contacts.size(); ++k) {
    const auto& w0 = dyn.initial.wall_contacts[k];
    if (w0.wall != 0) continue;
    const double d_dyn = final_fz[w0.i] - w0.force[2];
    num += std::pow(lin.wall_contacts[k].force[2] - d_dyn, 2);
    den += d_dyn * d_dyn;
  }
  out.base_force_error = std::sqrt(num / den);
  out.changed = lin.opened + lin.slid;
  std::printf("%s: ", options.active_set ? "active set" : "plain");
  std::printf("linear vs dynamics: %ld opened %ld slid, %ld unknowns, %ld sticking, %ld sliding, %d corrections, "
              "residual %.2e; displacement error %.3e, base force error %.3e\n",
              lin.opened, lin.slid, lin.dofs, lin.sticking, lin.sliding, lin.corrections, lin.residual,
              out.displacement_error, out.base_force_error);
  return out;
}

}  // namespace

TEST(LinearResponse, EqualsDynamicsAtSmallForceFrictionless) {
  const auto r = compare_routes(std::string(small_box) + "[contact]\nmu = 0\n");
  EXPECT_LT(r.displacement_error, 1e-5);
  EXPECT_LT(r.base_force_error, 1e-5);
}

TEST(LinearResponse, EqualsDynamicsAtSmallForceFrictional) {
  const auto r = compare_routes(std::string(small_box) + "[contact]\nmu = 1\n");
  EXPECT_LT(r.displacement_error, 1e-5);
  EXPECT_LT(r.base_force_error, 1e-5);
}

TEST(LinearResponse, ActiveSetFollowsDynamicsWhereWeakContactsGive) {
  // A settled 4 x 4 x 8 frictional box holds contacts of every strength,
  // some with overlaps near 1e-11 d carrying 1e-6 mg; a 0.1 mg load asks
  // more of them than they can give. Damped dynamics lets them open or slip;
  // the plain linear answer keeps them as springs (in tension, or beyond the
  // Coulomb cone). Measured: base force error 6.0e-5 with the active set
  // (4 contacts opened), 5.8e-3 without.
  const std::string box =
      "[box]\nn = 4\nlayers = 8\n[contact]\nmu = 1\n[load]\nforce = 0.1\n[dem]\n"
      "settle_ke_tol = 1e-24\nrelax_ke_tol = 1e-26\nforce_tol = 1e-11\ncheck_every = 500\n";
  LinearOptions plain;
  plain.active_set = false;
  const Comparison with = compare_routes(box), without = compare_routes(box, plain);
  EXPECT_GT(with.changed, 0);
  EXPECT_LT(with.base_force_error, 2e-4);
  EXPECT_GT(without.base_force_error, 10 * with.base_force_error);
}
