// The coarse-graining on real settled packings from the DEM engine (and
// from LAMMPS running the deck `cvd lammps` writes): torque balance shows
// as a vanishing antisymmetric part, momentum balance holds with the
// weight, the load and the wall contacts, the base map integrates to the
// base force the DEM reports, and the two engines give the same response.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "app/scene.hpp"
#include "dem/cg/coarse_grain.hpp"
#include "dem/cg/kernel.hpp"
#include "dem/cg/samples.hpp"
#include "dem/cg/wall_force.hpp"
#include "dem/derived.hpp"
#include "dem/engine.hpp"
#include "dem/lammps_deck.hpp"
#include "dem/lammps_dump.hpp"
#include "dem/packing.hpp"
#include "dem/protocol.hpp"
#include "dem/snapshot_io.hpp"
#include <sys/wait.h>
#include <fstream>
#include <sstream>
#include "tests/support/test_support.hpp"

namespace cvd::cg {
namespace {

namespace fs = std::filesystem;

// Small frictional box, settled to the reference tolerances of docs/model.md §5.
const char* settled_scene = R"(
[box]
n = 3
layers = 4
[load]
force = 5
[contact]
mu = 1
[dem]
check_every = 500
)";

struct DemRun {
  dem::DemConfig config;
  dem::ProtocolResult result;
  std::vector<long> loaded;
};

const DemRun& settled_run() {
  static const DemRun run = [] {
    DemRun r;
    r.config = app::parse_scene_string(settled_scene, "<cg test>").dem;
    r.loaded = dem::loaded_particles(r.config.box, r.config.load.particles);
    dem::Engine e(r.config, dem::fcc_packing(r.config), 1);  // 72 particles: one thread is fastest
    const auto t0 = std::chrono::steady_clock::now();
    r.result = dem::run_protocol(e, r.config, r.loaded, {});
    std::printf("[ measured ] settle %lld steps, relax %lld steps, %.1f s\n",
                static_cast<long long>(r.result.settle.steps), static_cast<long long>(r.result.relax.steps),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return r;
  }();
  return run;
}

// Torque balance of every particle makes the antisymmetric part of the
// total stress vanish: sum_c (f_c b_c - b_c f_c)/2 = sum over particles of
// their torques. Each kernel integrates to one, so this sum is the volume
// integral of the coarse-grained antisymmetric field, checked here by
// quadrature. Pointwise the field is not zero in a frictional packing:
//   A(r) = sum_i sum_{c of i} tau_c [psi_c(r) - phi(r - x_i)],
// of order (tangential force) x d / omega; it is measured and printed.
TEST(SettledPacking, AntisymmetricPartVanishesWithTorqueBalance) {
  const DemRun& r = settled_run();
  const auto d = dem::derive(r.config);
  const double reach = 3.0 + 1.0;  // kernel radius plus a branch
  const Lattice box = box_lattice({-0.5 * d.lx - reach, -0.5 * d.ly - reach, -reach},
                                  {0.5 * d.lx + reach, 0.5 * d.ly + reach, d.top_height + reach}, 0.2);
  const double cell = box.axis[0][0] * box.axis[1][1] * box.axis[2][2];
  for (const dem::Snapshot* s : {&r.result.initial, &r.result.final_state}) {
    double tangential = 0, normal = 0;
    std::array<double, 3> total_anti{};
    double total_sym = 0;
    auto add = [&](const Vec3& f, const Vec3& b) {
      total_anti[0] += 0.5 * (f[1] * b[2] - f[2] * b[1]);
      total_anti[1] += 0.5 * (f[0] * b[2] - f[2] * b[0]);
      total_anti[2] += 0.5 * (f[0] * b[1] - f[1] * b[0]);
      total_sym += std::abs(f[0] * b[0]) + std::abs(f[1] * b[1]) + std::abs(f[2] * b[2]);
    };
    for (const auto& c : s->contacts) {
      const double L = std::sqrt(c.branch[0] * c.branch[0] + c.branch[1] * c.branch[1] + c.branch[2] * c.branch[2]);
      const double fn = (c.force[0] * c.branch[0] + c.force[1] * c.branch[1] + c.force[2] * c.branch[2]) / L;
      double ft2 = 0;
      for (int a = 0; a < 3; ++a) ft2 += std::pow(c.force[a] - fn * c.branch[a] / L, 2);
      tangential = std::max(tangential, std::sqrt(ft2));
      normal = std::max(normal, std::abs(fn));
      add(c.force, c.branch);
    }
    for (const auto& c : s->wall_contacts) add(c.force, c.branch);
    const Fields f = coarse_grain(*s, Samples::of(box), CgOptions{});
    double anti = 0, sym = 0;
    std::array<double, 3> integral{};
    for (std::size_t k = 0; k < f.n; ++k) {
      const auto a = f.antisymmetric(k);
      for (int c = 0; c < 3; ++c) {
        anti = std::max(anti, std::abs(a[c]));
        integral[c] += a[c] * cell;
      }
      for (double v : f.stress(k)) sym = std::max(sym, std::abs(v));
    }
    const double net = std::sqrt(total_anti[0] * total_anti[0] + total_anti[1] * total_anti[1] +
                                 total_anti[2] * total_anti[2]);
    std::printf("[ measured ] sum of antisymmetric dyads / sum |f.b| = %.3g; pointwise max |A| / max |sym| = "
                "%.3g (largest tangential force %.3g mg, normal %.3g mg)\n",
                net / total_sym, anti / sym, tangential, normal);
    EXPECT_GT(tangential, 0.1) << "a frictional packing carries tangential forces";
    EXPECT_LT(net, 1e-6 * total_sym);
    // The volume integral of the field is that sum (quadrature of the
    // truncated kernel at 0.2 d: a few 1e-4 of the field's scale).
    double qerr = 0;
    for (int c = 0; c < 3; ++c) qerr = std::max(qerr, std::abs(integral[c] - total_anti[c]));
    std::printf("[ measured ] |volume integral of A - sum| / sum |f.b| = %.3g\n", qerr / total_sym);
    EXPECT_LT(qerr, 1e-10 * total_sym);
  }
}

// The pointwise antisymmetric part is a real property of the contact
// stress of a frictional packing, not round-off: per particle the torque
// balance cancels the first moment, A ~ tau d grad(phi) ~ tau (d/omega) phi
// against sym ~ f d phi, so max|A| / max|sym| falls at least like 1/omega
// (faster once omega > d: the particles' dipoles also average out).
// Measured over the packing's volume, final state, omega 0.5, 1, 2.
TEST(SettledPacking, PointwiseAntisymmetricPartFallsAtLeastLikeOneOverOmega) {
  const DemRun& r = settled_run();
  const auto d = dem::derive(r.config);
  const Lattice inside = box_lattice({-0.5 * d.lx, -0.5 * d.ly, 0.0}, {0.5 * d.lx, 0.5 * d.ly, d.top_height}, 0.1);
  std::vector<double> ratio;
  const std::vector<double> omegas{0.5, 1.0, 2.0};
  for (double w : omegas) {
    CgOptions o;
    o.omega = w;
    const Fields f = coarse_grain(r.result.final_state, Samples::of(inside), o);
    double anti = 0, sym = 0;
    for (std::size_t k = 0; k < f.n; ++k) {
      for (double a : f.antisymmetric(k)) anti = std::max(anti, std::abs(a));
      for (double v : f.stress(k)) sym = std::max(sym, std::abs(v));
    }
    ratio.push_back(anti / sym);
    std::printf("[ measured ] omega %.1f: pointwise max|A| / max|sym| = %.3g, x omega = %.3g\n", w, anti / sym,
                anti / sym * w);
  }
  EXPECT_GT(ratio[1], 1e-3) << "a field, not round-off";
  // Each doubling of omega divides the ratio by at least 2 (1/omega).
  for (std::size_t i = 0; i + 1 < ratio.size(); ++i) EXPECT_GT(ratio[i] / ratio[i + 1], 1.8) << "omega " << omegas[i];
}

// Each vector build of the contact loop (taken at run time on CPUs that
// have it) and the portable one give the same fields to round-off, on every
// tensor component of a 3D box through the settled frictional packing. A
// build this CPU cannot run is reported skipped.
class CgVectorRoute : public testing::TestWithParam<CgRoute> {};

TEST_P(CgVectorRoute, AgreesWithThePortableRoute) {
  const CgRoute route = GetParam();
  if (!cg_route_available(route))
    GTEST_SKIP() << "route " << cg_route_name(route) << " not built or not supported by this CPU: not run";
  std::printf("[ route    ] %s: run\n", cg_route_name(route));
  const DemRun& r = settled_run();
  const auto d = dem::derive(r.config);
  const Lattice box =
      box_lattice({-0.5 * d.lx - 1, -0.5 * d.ly - 1, 0.0}, {0.5 * d.lx + 1, 0.5 * d.ly + 1, d.top_height + 1}, 0.2);
  CgOptions fast, peer;
  fast.route = route;
  peer.route = CgRoute::portable;
  for (const dem::Snapshot* s : {&r.result.initial, &r.result.final_state}) {
    const Fields a = coarse_grain(*s, Samples::of(box), fast), b = coarse_grain(*s, Samples::of(box), peer);
    ASSERT_EQ(a.contact.size(), b.contact.size());
    double diff = 0, peak = 0;
    for (std::size_t k = 0; k < a.contact.size(); ++k) {
      diff = std::max(diff, std::abs(a.contact[k] - b.contact[k]));
      peak = std::max(peak, std::abs(b.contact[k]));
    }
    std::printf("[ measured ] %zu points: %s vs portable route, max difference / max = %.3g\n", box.size(),
                cg_route_name(route), diff / peak);
    EXPECT_GT(peak, 1.0);
    EXPECT_LT(diff, 1e-12 * peak);
  }
}

INSTANTIATE_TEST_SUITE_P(SettledPacking, CgVectorRoute, testing::Values(CgRoute::avx2, CgRoute::avx512),
                         [](const testing::TestParamInfo<CgRoute>& route_info) { return std::string(cg_route_name(route_info.param)); });

// Central-difference divergence d_b sigma_ab at the middle node of a
// 3 x 3 x 3 lattice of spacing h.
std::array<double, 3> divergence_at_centre(const Fields& f, double h) {
  auto at = [](int i, int j, int k) { return static_cast<std::size_t>(i + 3 * (j + 3 * k)); };
  std::array<double, 3> d{};
  for (int a = 0; a < 3; ++a)
    d[a] = (f.contact[9 * at(2, 1, 1) + 3 * a + 0] - f.contact[9 * at(0, 1, 1) + 3 * a + 0] +
            f.contact[9 * at(1, 2, 1) + 3 * a + 1] - f.contact[9 * at(1, 0, 1) + 3 * a + 1] +
            f.contact[9 * at(1, 1, 2) + 3 * a + 2] - f.contact[9 * at(1, 1, 0) + 3 * a + 2]) /
           (2 * h);
  return d;
}

// Momentum balance in the settled and in the loaded packing: in statics
// div sigma = rho g + (applied force density) + (wall contact force density,
// the walls acting at their contact points), every density from the same
// kernel; the residual is the DEM's unbalanced force (< force_tol = 1e-6 mg
// per particle). A wide cutoff keeps the kernel's edge out of the differences.
TEST(SettledPacking, MomentumBalanceWithWeightLoadAndWalls) {
  const DemRun& r = settled_run();
  CgOptions opt;
  opt.cutoff = 5;
  opt.density = true;
  const Kernel k = make_kernel(opt.omega, opt.cutoff);
  const double h = 1e-3;
  const auto d = dem::derive(r.config);
  for (const dem::Snapshot* s : {&r.result.initial, &r.result.final_state}) {
    const bool loaded = s == &r.result.final_state;
    double worst = 0, scale = 0;
    for (const Vec3 c : {Vec3{0.2, 0.3, 1.3}, Vec3{-0.6, 0.1, 2.2}, Vec3{0.0, 0.0, d.top_height - 0.3},
                          Vec3{0.9, -1.1, 0.6}}) {
      const Lattice L = box_lattice({c[0] - h, c[1] - h, c[2] - h}, {c[0] + h, c[1] + h, c[2] + h}, h);
      const Fields f = coarse_grain(*s, Samples::of(L), opt);
      const auto div = divergence_at_centre(f, h);
      std::array<double, 3> rhs{0, 0, -r.config.protocol.gravity * f.density[13]};  // rho g
      if (loaded)
        for (long i : r.loaded) {
          const auto& x = s->position[static_cast<std::size_t>(i)];
          rhs[2] -= r.config.load.force / r.loaded.size() * point_weight(k, {c[0] - x[0], c[1] - x[1], c[2] - x[2]});
        }
      for (const auto& w : s->wall_contacts) {
        const double phi = point_weight(k, {c[0] - w.point[0], c[1] - w.point[1], c[2] - w.point[2]});
        for (int a = 0; a < 3; ++a) rhs[a] += w.force[a] * phi;
      }
      for (int a = 0; a < 3; ++a) {
        worst = std::max(worst, std::abs(div[a] - rhs[a]));
        scale = std::max(scale, std::abs(rhs[a]));
      }
    }
    std::printf("[ measured ] %s: |div sigma - rho g - f_load - f_walls| / max = %.3g\n",
                loaded ? "loaded" : "settled", worst / scale);
    EXPECT_GT(scale, 0.5);
    EXPECT_LT(worst, 1e-5 * scale);
  }
}

// The base map integrates to the base force the DEM reports (the sum of its
// base wall contacts), and the walls together carry the weight and the load.
TEST(SettledPacking, BaseForceMapIntegratesToTheDemBaseForce) {
  const DemRun& r = settled_run();
  const auto d = dem::derive(r.config);
  const Grid base = horizontal_plane("base", 0.0, d.lx, d.ly, 0.1);
  for (const dem::Snapshot* s : {&r.result.initial, &r.result.final_state}) {
    double dem_base = 0, all_walls = 0, weight = 0;
    for (const auto& w : s->wall_contacts) {
      if (w.wall == 0) dem_base += w.force[2];
      all_walls += w.force[2];
    }
    for (double m : s->mass) weight += m * r.config.protocol.gravity;
    if (s == &r.result.final_state) weight += r.config.load.force;
    const WallMap m = wall_force_map(*s, 0, base, 1.0, 3.0);
    double binned = 0, smoothed = 0;
    for (std::size_t k = 0; k < m.binned.size(); ++k) {
      binned += m.binned[k][2] * m.cell_area[k];
      smoothed += m.smoothed[k][2] * m.cell_area[k];
    }
    std::printf("[ measured ] base: DEM %.12g, binned map %.12g, smoothed map %.12g; all walls %.12g vs weight+load %.12g\n",
                dem_base, binned, smoothed, all_walls, weight);
    EXPECT_NEAR(binned, dem_base, 1e-12 * dem_base);
    EXPECT_NEAR(smoothed, dem_base, 5e-5 * dem_base);
    EXPECT_NEAR(all_walls, weight, 1e-5 * weight);  // statics, to the DEM's force tolerance
  }
}

// The exit status of `cmd` (its output is not looked at).
int exit_status(const std::string& cmd) { return testing_support::run_command(cmd).status; }


// The same scene run natively and by LAMMPS from the deck of `cvd lammps`;
// `cvd cg` on both run directories gives the same response fields. The deck
// directory holds the scene (`cvd lammps` writes scene.resolved.toml), so
// `cvd cg` needs no --scene there; --scene still overrides it.
TEST(SettledPacking, NativeAndLammpsRunsGiveTheSameResponse) {
  const std::string lmp = CVD_LAMMPS;
  if (lmp.empty() || lmp.find("NOTFOUND") != std::string::npos) GTEST_SKIP() << "no lmp";
  const DemRun& r = settled_run();
  const fs::path root = fs::temp_directory_path() / ("cvd_cg_lammps_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const fs::path native = root / "native", deck = root / "lammps";
  fs::create_directories(native / "dem");
  const app::Scene scene = app::parse_scene_string(settled_scene, "<cg test>");
  std::ofstream(native / "scene.resolved.toml") << app::resolved_scene_toml(scene);
  dem::write_snapshot((native / "dem" / "initial.snap").string(), r.result.initial);
  dem::write_snapshot((native / "dem" / "final.snap").string(), r.result.final_state);
  std::ofstream(root / "scene.toml") << settled_scene;
  ASSERT_EQ(exit_status(std::string(CVD_BINARY) + " lammps " + (root / "scene.toml").string() + " -o " +
                        deck.string() + " > /dev/null"), 0);
  ASSERT_EQ(exit_status("cd '" + deck.string() + "' && OMP_NUM_THREADS=1 " + lmp +
                        " -in in.cvd -log log.lammps -screen none > lmp.out 2>&1"), 0);
  // The scene `cvd lammps` left in the deck is the scene it was given.
  ASSERT_TRUE(fs::exists(deck / "scene.resolved.toml"));
  EXPECT_FALSE(fs::exists(deck / "scene.resolved.toml.tmp"));
  auto settings = [](const app::Scene& sc) {  // the resolved text less its first line (names the source)
    const std::string t = app::resolved_scene_toml(sc);
    return t.substr(t.find('\n') + 1);
  };
  EXPECT_EQ(settings(app::parse_scene_file((deck / "scene.resolved.toml").string())), settings(scene));
  ASSERT_EQ(exit_status(std::string(CVD_BINARY) + " cg " + native.string() + " > /dev/null"), 0);
  ASSERT_EQ(exit_status(std::string(CVD_BINARY) + " cg " + deck.string() + " > /dev/null"), 0);
  for (const char* grid : {"base.csv", "slice_y0.csv", "base_force.csv"}) {
    const auto a = cvd::testing_support::read_numeric_csv(native / "cg" / grid), b = cvd::testing_support::read_numeric_csv(deck / "cg" / grid);
    ASSERT_EQ(a.size(), b.size()) << grid;
    ASSERT_GT(a.size(), 100u);
    double diff = 0, peak = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
      for (std::size_t c = 0; c < a[k].size(); ++c) {
        if (c < (a[k].size() == 3 ? 2u : 3u)) {
          EXPECT_EQ(a[k][c], b[k][c]);  // same points
          continue;
        }
        diff = std::max(diff, std::abs(a[k][c] - b[k][c]));
        peak = std::max(peak, std::abs(a[k][c]));
      }
    std::printf("[ measured ] %s: native vs LAMMPS response, max difference / max = %.3g (max %.4g)\n", grid,
                diff / peak, peak);
    EXPECT_GT(peak, 0.1);
    EXPECT_LT(diff, 1e-6 * peak) << grid;
  }
  // --scene overrides the deck's scene: a coarser grid (spacing 0.2 instead
  // of 0.1) gives about a quarter of the base points.
  const std::size_t fine_points = cvd::testing_support::read_numeric_csv(deck / "cg" / "base.csv").size();
  std::ofstream(root / "coarse.toml") << settled_scene << "[cg]\nspacing = 0.2\n";
  ASSERT_EQ(exit_status(std::string(CVD_BINARY) + " cg " + deck.string() + " --scene " + (root / "coarse.toml").string() +
                        " > /dev/null"), 0);
  const std::size_t coarse_points = cvd::testing_support::read_numeric_csv(deck / "cg" / "base.csv").size();
  std::printf("[ measured ] base points: deck scene %zu, --scene with spacing 0.2: %zu\n", fine_points, coarse_points);
  EXPECT_LT(coarse_points * 3, fine_points);
  EXPECT_GT(coarse_points * 5, fine_points);
  if (!std::getenv("CVD_KEEP_TEST_DIRS")) fs::remove_all(root);
}

}  // namespace
}  // namespace cvd::cg
