// The resolved scene: every setting actually used, written as TOML that
// parses back to the same Scene (a test checks the round trip).
#include <toml++/toml.h>

#include <fmt/format.h>

#include <sstream>

#include "app/scene.hpp"

namespace cvd::app {
namespace {

toml::table law_table(const dem::ContactParameters& c) {
  return toml::table{{"kn", c.kn}, {"kt", c.kt}, {"gamma_n", c.gamma_n}, {"gamma_t", c.gamma_t}, {"mu", c.mu}};
}

const char* route_name(dem::Route r) {
  switch (r) {
    case dem::Route::dynamics: return "dynamics";
    case dem::Route::minimiser: return "minimiser";
    case dem::Route::linear: return "linear";
    default: return "auto";
  }
}

const char* wall_condition_name(fem::WallCondition w) {
  return w == fem::WallCondition::bonded ? "bonded" : w == fem::WallCondition::sliding ? "sliding" : "auto";
}

template <typename T>
toml::array array_of(const std::vector<T>& v) {
  toml::array a;
  for (const auto& x : v) a.push_back(static_cast<std::conditional_t<std::is_integral_v<T>, int64_t, double>>(x));
  return a;
}

}  // namespace

// Long: one line per key of docs/scenes.md, table by table in that page's order (as read_dem and read_fem read them).
std::string resolved_scene_toml(const Scene& s) {
  const auto& d = s.dem;
  toml::table walls;
  for (int w = 0; w < dem::wall_count; ++w) walls.insert(dem::wall_names[w], law_table(d.wall[w]));

  toml::table box{{"nx", d.box.nx}, {"ny", d.box.ny}, {"layers", d.box.layers},
                  {"vacancy_fraction", d.box.vacancy_fraction},
                  {"vacancy_seed", static_cast<std::int64_t>(d.box.vacancy_seed)}};
  // Equal spheres write no size keys: their resolved scene, and so their
  // scene hash, is the one they had before the keys existed.
  if (d.particle.size.spread > 0) {
    box.insert("size_spread", d.particle.size.spread);
    box.insert("size_distribution",
               d.particle.size.distribution == dem::SizeDistribution::gaussian ? "gaussian" : "uniform");
    box.insert("size_seed", static_cast<std::int64_t>(d.particle.size.seed));
  }

  const auto& p = d.protocol;
  toml::table root{
      {"name", s.name},
      {"particles", toml::table{{"diameter", d.particle.diameter}, {"mass", d.particle.mass}}},
      {"contact", law_table(d.contact)},
      {"walls", walls},
      {"box", box},
      {"load", toml::table{{"force", d.load.force}, {"particles", d.load.particles},
                           {"ramp_steps", d.load.ramp_steps}}},
      {"dem", toml::table{{"dt", p.dt}, {"gravity", p.gravity}, {"settle_ke_tol", p.settle_ke_tol},
                          {"relax_ke_tol", p.relax_ke_tol}, {"force_tol", p.force_tol},
                          {"max_steps", p.max_steps}, {"check_every", p.check_every},
                          {"checkpoint_every", p.checkpoint_every}, {"skin", p.skin},
                          {"threads", p.threads}, {"route", route_name(p.route)}}},
  };
  const auto& c = s.cg;
  root.insert("cg", toml::table{{"omega", c.omega}, {"cutoff", c.cutoff}, {"spacing", c.spacing},
                                {"base", c.base}, {"layers", array_of(c.layers)},
                                {"heights", array_of(c.heights)}, {"side_walls", c.side_walls},
                                {"central_slice", c.central_slice}, {"kinetic", c.kinetic},
                                {"density", c.density}, {"omega_sweep", array_of(c.omega_sweep)},
                                {"threads", c.threads}});
  const auto& f = s.fem;
  toml::table fem{{"enabled", f.enabled},
                  {"material", f.material == fem::Material::isotropic ? "isotropic"
                               : f.material == fem::Material::cubic   ? "cubic" : "lattice"},
                  {"degree", f.degree},
                  {"formulation", f.formulation == fem::Formulation::mixed          ? "mixed"
                                  : f.formulation == fem::Formulation::displacement ? "displacement" : "auto"},
                  {"mesh", f.mesh == fem::MeshSource::gmsh ? "gmsh" : "dealii"},
                  {"element_size", f.element_size},
                  {"load_element_size", f.load_element_size},
                  {"vertical_element_size", f.vertical_element_size},
                  {"global_refinements", f.global_refinements},
                  {"adaptive_cycles", f.adaptive_cycles},
                  {"load_refinements", f.load_refinements},
                  {"load_radius", f.load_radius},
                  {"base", wall_condition_name(f.base)},
                  {"sides", wall_condition_name(f.sides)},
                  {"solver", f.solver == fem::Solver::cg_amg ? "cg-amg"
                             : f.solver == fem::Solver::direct ? "direct" : "auto"},
                  {"tolerance", f.tolerance},
                  {"max_iterations", f.max_iterations}};
  if (f.material == fem::Material::isotropic) {
    fem.insert("E", f.youngs_modulus);
    fem.insert("nu", f.poisson_ratio);
  } else if (f.material == fem::Material::cubic) {
    fem.insert("C11", f.c11);
    fem.insert("C12", f.c12);
    fem.insert("C44", f.c44);
  }
  // fem.accuracy stands for the element and the sizes it chose (the parser
  // chooses them again): giving both would contradict.
  if (f.accuracy.requested > 0) {
    for (const char* k : fem_keys_chosen_by_accuracy) fem.erase(k);
    fem.insert("accuracy", f.accuracy.requested);
  }
  root.insert("fem", fem);
  root.insert("compare", toml::table{{"plane", s.compare.plane},
                                     {"fit_depth", s.compare.fit_depth == compare::FitDepth::geometry ? "geometry" : "free"},
                                     {"profile_bin", s.compare.profile_bin},
                                     {"four_fold_threshold", s.compare.four_fold_threshold},
                                     {"report", s.compare.report}});
  root.insert("output", toml::table{{"vtk", s.output.vtk}, {"contact_network", s.output.contact_network}});
  std::ostringstream out;
  out << "# Resolved scene: every setting used (from " << s.source << ")\n" << root << "\n";
  return out.str();
}

std::string scene_content(const std::string& resolved_toml) {
  std::istringstream in(resolved_toml);
  std::string line, out;
  bool header = true;
  while (std::getline(in, line)) {
    if (header && line.rfind('#', 0) == 0) continue;
    header = false;
    out += line + "\n";
  }
  return out;
}

// Without vacancies box.vacancy_seed draws nothing: it is hashed as its
// default, so a seed ensemble's runs at fraction 0 are one scene, run once
// (as equal spheres write no size_seed), and a run recorded before keeps
// its hash.
std::uint64_t scene_hash(const Scene& given) {
  Scene scene = given;
  if (scene.dem.box.vacancy_fraction == 0) scene.dem.box.vacancy_seed = dem::BoxParameters{}.vacancy_seed;
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a 64, as the binary files' checksum
  for (const char ch : scene_content(resolved_scene_toml(scene))) {
    h ^= static_cast<unsigned char>(ch);
    h *= 1099511628211ULL;
  }
  return h == 0 ? 1 : h;
}

std::string scene_hash_text(std::uint64_t hash) { return fmt::format("{:016x}", hash); }

}  // namespace cvd::app
