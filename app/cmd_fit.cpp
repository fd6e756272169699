// `cvd fit DIR`: the isotropic and the cubic solid fitted in the box itself
// (docs/comparison.md "Fitted constants"). Reads the run's DEM base-force map
// (cg/base_force.csv) and slice displacements (dem/*.snap), solves the
// scene's box once per candidate (one rank, deal.II's mesh generator with the
// scene's element sizes) and writes DIR/fit/summary.json: the best constants,
// their misfit and its flatness, beside the half-space nu (secondary).
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/compare_stages.hpp"
#include "app/errors.hpp"
#include "app/run_directory.hpp"
#include "app/scene.hpp"
#include "compare/base_force_smoothing.hpp"
#include "compare/constants_fit.hpp"
#include "compare/run_dir_io.hpp"
#include "dem/derived.hpp"
#include "app/fem_box_scene.hpp"
#include "fem/box_problem.hpp"
#include "fem/mpi_session.hpp"

namespace cvd::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Where the DEM was measured and what a candidate must reproduce there.
struct FitData {
  compare::ScalarMap base_points;          // the DEM base-force map's points
  std::vector<Vec3> slice_points;     // DEM particle centres near y = 0, outside 1 d of the load
  compare::FitTarget target;
  compare::PlaneKernel kernel;
};

FitData fit_data(const std::string& dir, const Scene& scene) {
  const dem::DerivedNumbers d = dem::derive(scene.dem);
  FitData data;
  compare::Table t;
  try {
    t = compare::read_table((fs::path(dir) / "cg" / "base_force.csv").string(), {"x", "y", "f_z"});
  } catch (const compare::InputFileError& e) {
    throw UsageError(e.what());
  }
  data.base_points = {t.column("x"), t.column("y"), std::vector<double>(t.rows(), 0.0)};
  data.target.base = t.column("f_z");
  const DemDisplacement u = dem_slice_displacement(dir, scene);
  const double exclude = 1.0;  // d, as the half-space fit: the load is spread over a particle
  for (std::size_t i = 0; i < u.x.size(); ++i) {
    if (std::hypot(u.x[i], u.y[i], u.z[i] - d.top_height) <= exclude) continue;
    // Inside the FEM box (a settled centre may sit a round-off outside its faces).
    data.slice_points.push_back({std::clamp(u.x[i], -0.5 * d.lx, 0.5 * d.lx), std::clamp(u.y[i], -0.5 * d.ly, 0.5 * d.ly),
                                 std::clamp(u.z[i], 0.0, d.top_height)});
    data.target.displacement.push_back(u.ux[i]);
    data.target.displacement.push_back(u.uz[i]);
  }
  data.kernel = {scene.cg.omega, scene.cg.cutoff, -0.5 * d.lx, 0.5 * d.lx, -0.5 * d.ly, 0.5 * d.ly};
  return data;
}

// One candidate solid: its base reactions smoothed with the DEM base-force
// map's kernel on that map's points, and its (u_x, u_z) at the DEM's points.
compare::FitResponse respond(const Scene& scene, const fem::FemConfig& f, const FitData& data) {
  std::vector<std::string> warnings;
  fem::ElasticBox box(fem::box_problem(fem_box_scene(scene.dem), f, "", warnings));
  try {
    box.run();
  } catch (const fem::SolverFailure& e) {
    throw RunFailure(std::string("fit: ") + e.what());
  }
  compare::PointForces reactions;
  for (const fem::BaseTraction& n : box.base_traction()) {
    reactions.x.push_back(n.x);
    reactions.y.push_back(n.y);
    reactions.f.push_back(n.force_z);
  }
  compare::FitResponse r;
  r.base = compare::smooth_point_forces(data.base_points, reactions, data.kernel).value;
  for (const Vec3& u : box.displacement_at(data.slice_points)) {
    r.displacement.push_back(u[0]);
    r.displacement.push_back(u[2]);
  }
  return r;
}

json misfit_json(const compare::ScaledMisfit& m) {
  return {{"misfit", m.misfit}, {"base_misfit", m.base}, {"displacement_misfit", m.displacement}};
}

// The isotropic fit: nu scanned over [0, 0.45] and refined, E in closed
// form at each nu (compare/constants_fit.hpp).
json fit_isotropic(const Scene& scene, const fem::FemConfig& base, const FitData& data) {
  json out;
  fmt::print("fit: isotropic nu in [0, 0.45] ...\n");
  std::cout.flush();
  const compare::OneRatioFit iso = compare::fit_one_ratio(
      [&](double nu) {
        fem::FemConfig f = base;
        f.material = fem::Material::isotropic;
        f.youngs_modulus = 1;
        f.poisson_ratio = nu;
        return respond(scene, f, data);
      },
      data.target, 0.0, 0.45, 7, 1e-3);
  out = misfit_json(iso.at_best);
  out["nu"] = iso.best;
  out["E"] = iso.at_best.scale;
  out["within_10_percent"] = {iso.within_10_percent_lo, iso.within_10_percent_hi};
  out["curvature_of_misfit_squared"] = iso.curvature;
  out["solves"] = iso.solves.size();
  json scan = json::array();
  for (const auto& [nu, m] : iso.solves) scan.push_back({nu, m.misfit});
  out["misfit_by_nu"] = scan;
  // A best at an end of the range is no minimum: the data want a ratio outside it.
  if (iso.best <= 0.0 + 1e-3 || iso.best >= 0.45 - 1e-3)
    out["at_range_end"] = "the best nu lies at an end of the range [0, 0.45]";
  fmt::print("fit: isotropic nu = {:.4f}, E = {:.5g}, misfit {:.4g} ({} solves)\n", iso.best, iso.at_best.scale,
             iso.at_best.misfit, iso.solves.size());
  return out;
}

// The cubic fit: C12/C11 and C44/C11 by a two-ratio search, C11 in closed
// form at each pair (compare/constants_fit.hpp).
json fit_cubic(const Scene& scene, const fem::FemConfig& base, const FitData& data) {
  json out;
  fmt::print("fit: cubic C12/C11, C44/C11 ...\n");
  std::cout.flush();
  auto admissible = [](const std::array<double, 2>& q) { return q[0] > -0.49 && q[0] < 0.99 && q[1] > 0.01; };
  const compare::TwoRatioFit c = compare::fit_two_ratios(
      [&](const std::array<double, 2>& q) {
        fem::FemConfig f = base;
        f.material = fem::Material::cubic;
        f.c11 = 1;
        f.c12 = q[0];
        f.c44 = q[1];
        return respond(scene, f, data);
      },
      data.target, admissible, {0.1, 0.1}, {0.8, 0.8}, 3);
  const double c11 = c.at_best.scale;
  out = misfit_json(c.at_best);
  out["C11"] = c11;
  out["C12"] = c.best[0] * c11;
  out["C44"] = c.best[1] * c11;
  out["C12_over_C11"] = c.best[0];
  out["C44_over_C11"] = c.best[1];
  out["zener_ratio"] = 2 * c.best[1] / (1 - c.best[0]);
  out["within_10_percent_half_range"] = c.within_10_percent_half_range;
  out["curvature_of_misfit_squared"] = c.curvature;
  out["solves"] = c.solves;
  out["optimiser_status"] = c.optimiser_status;
  fmt::print("fit: cubic C12/C11 = {:.4f}, C44/C11 = {:.4f} (Zener {:.4f}), C11 = {:.5g}, misfit {:.4g} "
             "({} solves)\n",
             c.best[0], c.best[1], 2 * c.best[1] / (1 - c.best[0]), c11, c.at_best.misfit, c.solves);
  return out;
}

// The command: the run's DEM maps as the target, the fits, fit/summary.json.
int run_fit(const std::string& dir, bool cubic) {
  const fs::path scene_path = fs::path(dir) / "scene.resolved.toml";
  if (!fs::exists(scene_path)) throw UsageError(scene_path.string() + ": missing (not a run directory?)");
  const Scene scene = parse_scene_file(scene_path.string());
  fem::MpiSession mpi;
  if (mpi.size() > 1) throw UsageError("cvd fit runs on one rank (its solves are small and many)");
  const RunDirectoryLock lock(dir);
  check_stage_files(dir, scene, false);  // the cg/ maps it fits to belong to this scene
  const FitData data = fit_data(dir, scene);
  fem::FemConfig base = scene.fem;
  base.mesh = fem::MeshSource::dealii;
  base.adaptive_cycles = 0;

  json out = {{"scene_hash", scene_hash_text(scene_hash(scene))},
              {"definition", "misfit = sqrt((m_b^2 + m_u^2)/2): m_b the relative L2 of the base-force map (FEM "
                             "reactions smoothed with the DEM map's kernel), m_u that of the slice (u_x, u_z) "
                             "with the scale (E or C11) in closed form (docs/comparison.md)"},
              {"mesh", fmt::format("deal.II generator, element {} d, {} d under the load, degree {}",
                                   base.element_size, base.load_element_size, base.degree)},
              {"base_points", data.target.base.size()},
              {"displacement_points", data.slice_points.size()}};
  out["isotropic"] = fit_isotropic(scene, base, data);
  if (cubic) out["cubic"] = fit_cubic(scene, base, data);
  double g = 0;
  if (const auto nu = fitted_dem_nu(dir, scene, &g))
    out["half_space_nu"] = {{"nu", *nu}, {"shear_modulus", g},
                            {"note", "half-space fit of the slice displacements: a quick estimate, biased in a "
                                     "confined box (secondary)"}};
  const fs::path fit_dir = fs::path(dir) / "fit";
  fs::create_directories(fit_dir);
  compare::write_text_atomically((fit_dir / "summary.json").string(), out.dump(2) + "\n");
  fmt::print("fit: wrote {}\n", (fit_dir / "summary.json").string());
  return 0;
}

bool registered = register_command(
    {"fit", "Isotropic and cubic constants fitted to the DEM in the box itself (FEM solves in the loop)", 45,
     [](CLI::App& sub) -> std::function<int()> {
       auto dir = std::make_shared<std::string>();
       auto no_cubic = std::make_shared<bool>(false);
       sub.add_option("dir", *dir, "Run directory (scene.resolved.toml, cg/, dem/)")->required();
       sub.add_flag("--no-cubic", *no_cubic, "Only the isotropic fit");
       return [dir, no_cubic] { return run_fit(*dir, !*no_cubic); };
     }});

}  // namespace
}  // namespace cvd::app
