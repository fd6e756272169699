// `cvd fit DIR`: the isotropic and the cubic solid fitted in the box itself
// (docs/comparison.md "Fitted constants"). Reads the run's DEM base-force map
// (cg/base_force.csv) and slice displacements (dem/*.snap), solves the
// scene's box once per candidate (one rank, deal.II's mesh generator with the
// scene's element sizes) and writes DIR/fit/summary.json: the best constants,
// their misfit and its flatness, beside the half-space nu (secondary).
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <sys/resource.h>

#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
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
#include "build_info.hpp"
#include "fem/box_problem.hpp"
#include "fem/box_stage.hpp"
#include "fem/gmsh_mesh.hpp"
#include "fem/materials.hpp"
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

// The box every candidate is solved in: the scene's box, walls, load disc,
// degree and graded mesh (gmsh on meshes/box.geo as the FEM stage makes it,
// or deal.II's graded generator when the scene asks for it), in one
// formulation for every candidate, so that all candidates share one
// discretisation and their misfits compare: the displacement formulation at
// the scene's degree for the fit, the mixed one (Taylor-Hood Q2-Q1) for the
// check of its answer (docs/comparison.md "Locking check"). The mesh, DoFs, constraints
// and sparsity pattern are set up by the first solve; each later candidate
// changes only the stiffness (ElasticBox::solve_with_stiffness, the AMG
// reused while it pays). The base smoothing (reactions -> the DEM map's
// points) and the slice points' location depend on the mesh and the points
// only, so they are built once too.
class FitBox {
 public:
  FitBox(const Scene& scene, const FitData& data, const std::string& msh, bool reuse_amg,
         fem::Formulation formulation = fem::Formulation::displacement)
      : data_(data), reuse_amg_(reuse_amg) {
    fem::FemConfig f = scene.fem;
    f.formulation = formulation;
    f.adaptive_cycles = 0;
    std::vector<std::string> warnings;
    try {
      problem_ = fem::box_problem(fem_box_scene(scene.dem), f, msh, warnings);
    } catch (const fem::MaterialError& e) {
      throw SceneError(scene.source, 0, "fem.material", e.what());
    }
    if (problem_.mesh.source == fem::MeshSource::gmsh) {
      try {
        fem::make_gmsh_mesh(problem_, build::gmsh, 0);
      } catch (const fem::GmshError& e) {
        throw RunFailure(e.what());
      }
    }
  }

  // One candidate solid: its base reactions smoothed with the DEM base-force
  // map's kernel on that map's points, and its (u_x, u_z) at the DEM's points.
  compare::FitResponse respond(const fem::Voigt& stiffness) {
    try {
      if (!box_) {
        problem_.stiffness = stiffness;
        box_ = std::make_unique<fem::ElasticBox>(problem_);
        box_->run();
      } else {
        box_->solve_with_stiffness(stiffness, reuse_amg_ ? 3.0 : 0.0);
      }
    } catch (const fem::SolverFailure& e) {
      throw RunFailure(std::string("fit: ") + e.what());
    }
    const fem::CycleReport& c = box_->report().cycles.back();
    ++solves_;
    if (box_->report().solver == "cg-amg" && !c.preconditioner_reused) ++fresh_amg_;
    iterations_ += c.iterations;
    solve_seconds_ += c.solve_seconds;
    const std::vector<fem::BaseTraction> nodes = box_->base_traction();
    if (!smoothing_) {
      std::vector<double> x, y;
      for (const fem::BaseTraction& n : nodes) x.push_back(n.x), y.push_back(n.y);
      smoothing_ = std::make_unique<compare::PointForceSmoothing>(data_.base_points, x, y, data_.kernel);
    }
    std::vector<double> forces;
    for (const fem::BaseTraction& n : nodes) forces.push_back(n.force_z);
    compare::FitResponse r;
    r.base = smoothing_->apply(forces);
    for (const Vec3& u : box_->displacement_at(data_.slice_points)) {
      r.displacement.push_back(u[0]);
      r.displacement.push_back(u[2]);
    }
    fmt::print("fit: {} solve {}: {} iterations ({}), {:.2f} s\n", box_->report().elements, solves_, c.iterations,
               c.preconditioner_reused ? "AMG reused" : "AMG built", c.solve_seconds);
    std::cout.flush();
    return r;
  }

  std::string elements() const {
    return problem_.formulation == fem::Formulation::mixed ? "Q2-Q1" : fmt::format("Q{}", problem_.degree);
  }

  json describe() const {
    const fem::MeshOptions& m = problem_.mesh;
    json out = {{"mesh", fmt::format("{}, element {:.3g} d, {:.3g} d under the load, vertical {:.3g} d",
                                     m.source == fem::MeshSource::gmsh ? "gmsh (meshes/box.geo, the FEM stage's)"
                                                                       : "deal.II generator (graded)",
                                     m.element_size, m.load_element_size, m.vertical_element_size)},
                {"formulation", problem_.formulation == fem::Formulation::mixed
                                    ? std::string("mixed, Taylor-Hood Q2-Q1")
                                    : fmt::format("displacement, Q{}, for every candidate", problem_.degree)},
                {"elements", elements()},
                {"solves", solves_}, {"amg_builds", fresh_amg_}, {"cg_iterations", iterations_},
                {"solve_seconds", solve_seconds_}};
    if (box_) {
      out["cells"] = box_->report().cycles.back().cells;
      out["dofs"] = box_->report().cycles.back().dofs;
    }
    if (smoothing_) out["base_smoothing_weights"] = smoothing_->weights();
    return out;
  }

 private:
  const FitData& data_;
  bool reuse_amg_;
  fem::ElasticProblem problem_;
  std::unique_ptr<fem::ElasticBox> box_;
  std::unique_ptr<compare::PointForceSmoothing> smoothing_;
  int solves_ = 0, fresh_amg_ = 0;
  long iterations_ = 0;
  double solve_seconds_ = 0;
};

json misfit_json(const compare::ScaledMisfit& m) {
  return {{"misfit", m.misfit}, {"base_misfit", m.base}, {"displacement_misfit", m.displacement}};
}

// The isotropic fit: nu scanned over [0, 0.45] and refined, E in closed
// form at each nu (compare/constants_fit.hpp).
json fit_isotropic(FitBox& box, const FitData& data) {
  json out;
  fmt::print("fit: isotropic nu in [0, 0.45] ...\n");
  std::cout.flush();
  const compare::OneRatioFit iso = compare::fit_one_ratio(
      [&](double nu) { return box.respond(fem::cubic_voigt(fem::isotropic_constants(1, nu))); },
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
json fit_cubic(FitBox& box, const FitData& data) {
  json out;
  fmt::print("fit: cubic C12/C11, C44/C11 ...\n");
  std::cout.flush();
  auto admissible = [](const std::array<double, 2>& q) { return q[0] > -0.49 && q[0] < 0.99 && q[1] > 0.01; };
  const compare::TwoRatioFit c = compare::fit_two_ratios(
      [&](const std::array<double, 2>& q) { return box.respond(fem::cubic_voigt({1, q[0], q[1]})); },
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
  // A best on the admissible region's edge is no minimum: the data want a solid outside it.
  if (c.best[0] >= 0.99 - 1e-3 || c.best[0] <= -0.49 + 1e-3 || c.best[1] <= 0.01 + 1e-3)
    out["at_range_end"] = "the best ratios lie on the edge of the region searched (-0.49 < C12/C11 < 0.99, "
                          "C44/C11 > 0.01)";
  if (fem::resolved_formulation(fem::Formulation::automatic, fem::cubic_voigt({1, c.best[0], c.best[1]})) ==
      fem::Formulation::mixed)
    out["locking"] = "the best solid's bulk-to-shear ratio is that of an isotropic nu above 0.3, where the "
                     "displacement formulation the fit solves in stiffens (locks); the FEM stage would solve it "
                     "in the mixed formulation";
  fmt::print("fit: cubic C12/C11 = {:.4f}, C44/C11 = {:.4f} (Zener {:.4f}), C11 = {:.5g}, misfit {:.4g} "
             "({} solves)\n",
             c.best[0], c.best[1], 2 * c.best[1] / (1 - c.best[0]), c11, c.at_best.misfit, c.solves);
  return out;
}

// The fit's best solid of one kind solved once more in the mixed formulation
// on the same mesh, and polished there when polish_solves > 1
// (compare::check_discretisation, docs/comparison.md "Locking check").
// `solid` maps the fit's ratios to a unit-scale stiffness.
json check_in_mixed(FitBox& mixed, const FitData& data, const char* kind, const std::vector<double>& fitted,
                    const json& fit, const std::vector<std::array<double, 2>>& ranges,
                    const std::function<fem::Voigt(const std::vector<double>&)>& solid,
                    const std::function<bool(const std::vector<double>&)>& admissible,
                    const std::vector<std::string>& names, int polish_solves, const std::string& fit_elements,
                    std::vector<double>& base_map) {
  fmt::print("fit: {} best re-solved in the mixed formulation{} ...\n", kind,
             polish_solves > 1 ? fmt::format(" and polished (at most {} solves)", polish_solves) : "");
  std::cout.flush();
  compare::ScaledMisfit in_fit;
  in_fit.misfit = fit["misfit"].get<double>();
  in_fit.base = fit["base_misfit"].get<double>();
  in_fit.displacement = fit["displacement_misfit"].get<double>();
  // Each solve's base map kept, so that the reported solid's is written without solving it again.
  std::vector<std::pair<std::vector<double>, std::vector<double>>> maps;
  const compare::DiscretisationCheck c = compare::check_discretisation(
      [&](const std::vector<double>& q) {
        compare::FitResponse r = mixed.respond(solid(q));
        maps.emplace_back(q, r.base);
        return r;
      },
      data.target, fitted, in_fit, ranges, admissible, polish_solves);
  for (const auto& [q, b] : maps)
    if (q == c.polished) base_map = b;
  json out = misfit_json(c.checked);
  out["scale"] = c.checked.scale;
  out["misfit_in_fit"] = c.in_fit.misfit;
  out["misfit_allowance"] = c.misfit_allowance;
  out["solves"] = c.solves;
  out["discretisation_limited"] = c.discretisation_limited;
  std::string text = fmt::format("misfit {} {:.3g}, mixed {:.3g}", fit_elements, c.in_fit.misfit, c.checked.misfit);
  if (polish_solves > 1) {
    json polish = misfit_json(c.at_polished);
    polish["scale"] = c.at_polished.scale;
    for (std::size_t i = 0; i < names.size(); ++i) polish[names[i]] = c.polished[i];
    polish["optimiser_status"] = c.optimiser_status;
    polish["solve_budget"] = polish_solves;
    out["polished"] = polish;
    std::string ratios;
    for (std::size_t i = 0; i < names.size(); ++i)
      ratios += fmt::format("{}{} = {:.4g}", i ? ", " : "", names[i], c.polished[i]);
    text += fmt::format("; polished in the mixed formulation: {}, misfit {:.3g}", ratios, c.at_polished.misfit);
  }
  text += c.discretisation_limited
              ? fmt::format(": the fitted constants are discretisation-limited (the misfit moves by more than the "
                            "fit's +10 % flatness band, {:.2g}{})",
                            c.misfit_allowance, polish_solves > 1 ? ", or the polished ratios leave its ranges" : "")
              : fmt::format(": within the fit's +10 % flatness band ({:.2g})", c.misfit_allowance);
  out["text"] = text;
  fmt::print("fit: {} {}\n", kind, text);
  return out;
}

// Peak resident memory of this process so far [MB] (Linux: ru_maxrss in KiB).
double peak_memory_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

// The command: the run's DEM maps as the target, the fits, fit/summary.json.
// Long: it reads as the command's steps in order (target, box, isotropic
// fit, cubic fit, mixed re-solves, summary), each a call.
int run_fit(const std::string& dir, bool cubic, bool reuse_amg, bool check, int polish_solves) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path scene_path = fs::path(dir) / "scene.resolved.toml";
  if (!fs::exists(scene_path)) throw UsageError(scene_path.string() + ": missing (not a run directory?)");
  const Scene scene = parse_scene_file(scene_path.string());
  fem::MpiSession mpi;
  if (mpi.size() > 1) throw UsageError("cvd fit runs on one rank (its solves are small and many)");
  const RunDirectoryLock lock(dir);
  check_stage_files(dir, scene, false);  // the cg/ maps it fits to belong to this scene
  const FitData data = fit_data(dir, scene);
  const fs::path fit_dir = fs::path(dir) / "fit";
  fs::create_directories(fit_dir);
  FitBox box(scene, data, (fit_dir / "box.msh").string(), reuse_amg);

  json out = {{"scene_hash", scene_hash_text(scene_hash(scene))},
              {"definition", "misfit = sqrt((m_b^2 + m_u^2)/2): m_b the relative L2 of the base-force map (FEM "
                             "reactions smoothed with the DEM map's kernel), m_u that of the slice (u_x, u_z) "
                             "with the scale (E or C11) in closed form (docs/comparison.md)"},
              {"base_points", data.target.base.size()},
              {"displacement_points", data.slice_points.size()}};
  out["isotropic"] = fit_isotropic(box, data);
  if (out["isotropic"]["nu"].get<double>() > fem::mixed_above_poisson_ratio)
    out["isotropic"]["locking"] = fmt::format(
        "the best nu lies above {}, where the displacement formulation the fit solves in stiffens (locks); "
        "the FEM stage would solve it in the mixed formulation",
        fem::mixed_above_poisson_ratio);
  if (cubic) out["cubic"] = fit_cubic(box, data);
  // The fitted solids' base-force maps (the FEM reactions smoothed with the
  // DEM map's kernel on its points): the fit's best solved once more for its map.
  const fem::Voigt iso_solid = fem::cubic_voigt(fem::isotropic_constants(1, out["isotropic"]["nu"].get<double>()));
  const fem::Voigt cubic_solid =
      cubic ? fem::cubic_voigt({1, out["cubic"]["C12_over_C11"].get<double>(), out["cubic"]["C44_over_C11"].get<double>()})
            : fem::Voigt{};
  std::vector<std::string> map_columns{"x", "y", "isotropic"};
  std::vector<std::vector<double>> map_data{data.base_points.x, data.base_points.y, box.respond(iso_solid).base};
  if (cubic) map_columns.push_back("cubic"), map_data.push_back(box.respond(cubic_solid).base);
  const int map_solves = cubic ? 2 : 1;
  if (check) {
    FitBox mixed(scene, data, (fit_dir / "box.msh").string(), reuse_amg, fem::Formulation::mixed);
    json& iso = out["isotropic"];
    const double nu = iso["nu"].get<double>();
    iso["mixed_check"] = check_in_mixed(
        mixed, data, "isotropic", {nu}, iso, {{iso["within_10_percent"][0].get<double>(), iso["within_10_percent"][1].get<double>()}},
        [](const std::vector<double>& q) { return fem::cubic_voigt(fem::isotropic_constants(1, q[0])); },
        // The mixed formulation does not lock: the polish may go past the fit's 0.45.
        [](const std::vector<double>& q) { return q[0] >= 0.0 && q[0] <= 0.499; }, {"nu"}, polish_solves,
        box.elements(), map_data.emplace_back());
    map_columns.push_back("isotropic_mixed");
    if (cubic) {
      json& cub = out["cubic"];
      const std::vector<double> q{cub["C12_over_C11"].get<double>(), cub["C44_over_C11"].get<double>()};
      const double h0 = cub["within_10_percent_half_range"][0].get<double>();
      const double h1 = cub["within_10_percent_half_range"][1].get<double>();
      cub["mixed_check"] = check_in_mixed(
          mixed, data, "cubic", q, cub, {{q[0] - h0, q[0] + h0}, {q[1] - h1, q[1] + h1}},
          [](const std::vector<double>& r) { return fem::cubic_voigt({1, r[0], r[1]}); },
          [](const std::vector<double>& r) { return r[0] > -0.49 && r[0] < 0.99 && r[1] > 0.01; },
          {"C12_over_C11", "C44_over_C11"}, polish_solves, box.elements(), map_data.emplace_back());
      map_columns.push_back("cubic_mixed");
    }
    out["discretisation_check"] = mixed.describe();
  }
  compare::write_table((fit_dir / "base_force_fitted.csv").string(), map_columns, map_data);
  out["base_force_map"] = {{"file", "fit/base_force_fitted.csv"}, {"columns", map_columns}};
  double g = 0;
  if (const auto nu = fitted_dem_nu(dir, scene, &g))
    out["half_space_nu"] = {{"nu", *nu}, {"shear_modulus", g},
                            {"note", "half-space fit of the slice displacements: a quick estimate, biased in a "
                                     "confined box (secondary)"}};
  out["box"] = box.describe();
  out["box"]["map_solves"] = map_solves;  // of its solves, the best solids again for their maps
  out["mesh"] = out["box"]["mesh"];  // what the report names
  out["formulation"] = out["box"]["formulation"];
  out["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out["peak_memory_mb"] = peak_memory_mb();
  compare::write_text_atomically((fit_dir / "summary.json").string(), out.dump(2) + "\n");
  fmt::print("fit: {} solves, {} AMG builds, {:.1f} s, peak memory {:.0f} MB; wrote {}\n",
             out["box"]["solves"].get<int>(), out["box"]["amg_builds"].get<int>(), out["wall_seconds"].get<double>(),
             out["peak_memory_mb"].get<double>(), (fit_dir / "summary.json").string());
  return 0;
}

bool registered = register_command(
    {"fit", "Isotropic and cubic constants fitted to the DEM in the box itself (FEM solves in the loop)", 45,
     [](CLI::App& sub) -> std::function<int()> {
       auto dir = std::make_shared<std::string>();
       auto no_cubic = std::make_shared<bool>(false);
       auto fresh_amg = std::make_shared<bool>(false);
       auto no_check = std::make_shared<bool>(false);
       auto polish = std::make_shared<int>(0);
       sub.add_option("dir", *dir, "Run directory (scene.resolved.toml, cg/, dem/)")->required();
       sub.add_flag("--no-cubic", *no_cubic, "Only the isotropic fit");
       sub.add_flag("--fresh-amg", *fresh_amg,
                    "Build the AMG preconditioner for every solve (default: reuse it while it pays)");
       sub.add_flag("--no-mixed-check", *no_check,
                    "Skip re-solving the best solids in the mixed formulation (the locking check)");
       sub.add_option("--polish", *polish,
                      "Polish each best solid in the mixed formulation by Levenberg-Marquardt, with at most this "
                      "many mixed solves per solid (default 0: the check's one solve only)")
           ->check(CLI::Range(0, 100));
       return [dir, no_cubic, fresh_amg, no_check, polish] {
         return run_fit(*dir, !*no_cubic, !*fresh_amg, !*no_check, *polish);
       };
     }});

}  // namespace
}  // namespace cvd::app
