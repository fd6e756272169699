// Scene parsing and validation: the one place that reads the scene format.
// Each section is read by TomlSection (typed, ranged, unknown keys refused),
// then cross-checks that need more than one section run at the end.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "app/budget.hpp"
#include "app/errors.hpp"
#include "app/scene.hpp"
#include "app/toml_section.hpp"
#include "dem/derived.hpp"
#include "dem/size_dispersity.hpp"
#include "dem/vacancies.hpp"
#include "fem/accuracy_choice.hpp"
#include "fem/formulation.hpp"
#include "fem/locking.hpp"

namespace cvd::app {
namespace {

const std::vector<std::string> law_keys = {"kn", "kt", "gamma_n", "gamma_t", "mu"};

// The largest vacancy fraction a scene may ask for.
constexpr double max_vacancy_fraction = 0.5;

// The largest relative spread of the diameters a scene may ask for: the
// smallest gaussian sphere is then 0.39 d, the smallest uniform one 0.65 d
// (dem/size_dispersity.hpp), and the sites 1.61 d and 1.35 d apart.
constexpr double max_size_spread = 0.2;

// The range of elastic moduli the FEM accepts [mg/d^2].
constexpr double min_modulus = 1e-100, max_modulus = 1e100;

// A contact law read on top of `base`: kt follows kn and gamma_t follows
// gamma_n / 2 when only the first is given.
dem::ContactParameters read_law(const TomlSection& s, dem::ContactParameters law, double mass) {
  const bool kt_given = s.has("kt"), gamma_t_given = s.has("gamma_t");
  law.kn = s.number("kn", law.kn, Range::positive);
  law.kt = kt_given ? s.number("kt", law.kt, Range::non_negative) : (s.has("kn") ? law.kn : law.kt);
  law.gamma_n = s.number("gamma_n", law.gamma_n, Range::non_negative);
  law.gamma_t = gamma_t_given ? s.number("gamma_t", law.gamma_t, Range::non_negative)
                              : (s.has("gamma_n") ? 0.5 * law.gamma_n : law.gamma_t);
  law.mu = s.number("mu", law.mu, Range::non_negative);
  // The stiffest mode's k/m (tangential, mass m/7 with rotation; docs/model.md
  // §3, dem/derived.hpp) must be a finite double, or no collision time or
  // stability bound exists.
  for (const auto& [key, k] : {std::pair<const char*, double>{"kn", law.kn}, {"kt", law.kt}})
    if (s.has(key) && !std::isfinite(7 * k / mass))
      s.fail(key, fmt::format("= {:g} is too stiff for the particle mass {:g}: k/m overflows double precision "
                              "(no finite collision time or stability bound)", k, mass));
  return law;
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// box.vacancy_fraction and box.vacancy_seed (dem/vacancies.hpp): the
// loaded sites are never emptied, so at most the other sites can be.
void read_vacancies(const TomlSection& box, dem::DemConfig& dem) {
  dem.box.vacancy_fraction = box.number("vacancy_fraction", 0.0, Range::non_negative);
  if (dem.box.vacancy_fraction > max_vacancy_fraction)
    box.fail("vacancy_fraction",
             fmt::format("must be at most {} (got {:g}): beyond that the packing is no longer a lattice with "
                         "defects", max_vacancy_fraction, dem.box.vacancy_fraction));
  dem.box.vacancy_seed = box.integer<std::uint64_t>("vacancy_seed", 1, 0, std::numeric_limits<std::int64_t>::max());
  const long sites = dem::particle_count(dem.box), vacant = dem::vacancy_count(dem.box);
  if (vacant > sites - dem.load.particles)
    box.fail("vacancy_fraction", fmt::format("empties {} of the {} sites, but the {} loaded ones are kept: at most {} "
                                             "can be emptied", vacant, sites, dem.load.particles,
                                             sites - dem.load.particles));
}

// The [box], [particle], [contact], [walls], [load] and [dem] tables, key
// by key. Long (about 95 lines) because it is the table of docs/scenes.md
// written out: one line per key with its range, in the order of that page;
// split, the keys of one table would sit in several places.
// box.size_spread, box.size_distribution and box.size_seed
// (dem/size_dispersity.hpp).
void read_size_dispersity(const TomlSection& box, dem::DemConfig& dem) {
  auto& size = dem.particle.size;
  size.spread = box.number("size_spread", 0.0, Range::non_negative);
  if (size.spread > max_size_spread)
    box.fail("size_spread", fmt::format("must be at most {} (got {:g}): the smallest spheres would shrink towards "
                                        "nothing and the sites spread apart", max_size_spread, size.spread));
  const std::string distribution = box.choice("size_distribution", "uniform", {"uniform", "gaussian"});
  size.distribution =
      distribution == "gaussian" ? dem::SizeDistribution::gaussian : dem::SizeDistribution::uniform;
  size.seed = box.integer<std::uint64_t>("size_seed", 1, 0, std::numeric_limits<std::int64_t>::max());
}

// The DEM's tables ([particles], [contact], [walls], [box], [load], [dem]),
// key by key. Long: one line per key of docs/scenes.md, table by table in
// that page's order, so that the page and the parser can be read side by
// side; a function per table would pass the scene and the file around for a
// dozen lines each.
void read_dem(const std::string& file, const toml::table& root, Scene& scene) {
  auto& dem = scene.dem;

  TomlSection particles(file, root["particles"].as_table(), "particles", {"diameter", "mass"});
  particles.reject_unknown_keys();
  dem.particle.diameter = particles.number("diameter", 1.0, Range::positive);
  dem.particle.mass = particles.number("mass", 1.0, Range::positive);

  TomlSection contact(file, root["contact"].as_table(), "contact", law_keys);
  contact.reject_unknown_keys();
  dem.contact = read_law(contact, dem::ContactParameters{}, dem.particle.mass);

  // [walls] defaults to the particle law; [walls.sides] and [walls.<name>] refine it.
  std::vector<std::string> wall_keys = with(law_keys, {"sides"});
  for (const char* n : dem::wall_names) wall_keys.emplace_back(n);
  TomlSection walls(file, root["walls"].as_table(), "walls", wall_keys);
  walls.reject_unknown_keys();
  const dem::ContactParameters all_walls = read_law(walls, dem.contact, dem.particle.mass);
  TomlSection sides(file, walls.table("sides"), "walls.sides", law_keys, walls.line("sides"));
  sides.reject_unknown_keys();
  const dem::ContactParameters side_law = read_law(sides, all_walls, dem.particle.mass);
  for (int w = 0; w < dem::wall_count; ++w) {
    const char* n = dem::wall_names[w];
    TomlSection one(file, walls.table(n), std::string("walls.") + n, law_keys, walls.line(n));
    one.reject_unknown_keys();
    dem.wall[w] = read_law(one, w == 0 ? all_walls : side_law, dem.particle.mass);
  }

  TomlSection box(file, root["box"].as_table(), "box", {"n", "nx", "ny", "layers", "vacancy_fraction", "vacancy_seed",
                                                                "size_spread", "size_distribution", "size_seed"});
  box.reject_unknown_keys();
  if (box.has("n") && (box.has("nx") || box.has("ny")))
    box.fail(box.has("nx") ? "nx" : "ny", "contradicts box.n: give either n (square) or nx and ny");
  const int n = box.integer<int>("n", 7, 2);
  dem.box.nx = box.integer<int>("nx", n, 2);
  dem.box.ny = box.integer<int>("ny", box.has("nx") ? dem.box.nx : n, 2);
  dem.box.layers = box.integer<int>("layers", 14, 1);
  // Snapshots and checkpoints index particles with 32-bit integers.
  const double particle_count = 2.0 * dem.box.nx * dem.box.ny * dem.box.layers;
  if (particle_count > std::numeric_limits<std::int32_t>::max())
    box.fail(box.has("layers") ? "layers" : box.has("n") ? "n" : "nx",
             fmt::format("the box would hold {:.4g} particles, more than the {} a run can index", particle_count,
                         std::numeric_limits<std::int32_t>::max()));

  TomlSection load(file, root["load"].as_table(), "load", {"force", "particles", "ramp_steps"});
  load.reject_unknown_keys();
  dem.load.force = load.number("force", 1.0, Range::non_negative);
  dem.load.particles = load.integer<int>("particles", 2, 1);
  dem.load.ramp_steps = load.integer("ramp_steps", 0, 0);
  if (dem.load.particles > dem::top_layer_count(dem.box))
    load.fail("particles", fmt::format("the top layer holds only {} particles",
                                       dem::top_layer_count(dem.box)));
  read_vacancies(box, dem);
  read_size_dispersity(box, dem);

  TomlSection run(file, root["dem"].as_table(), "dem",
                  {"dt", "steps_per_collision", "gravity", "settle_ke_tol", "relax_ke_tol",
                   "force_tol", "max_steps", "check_every", "checkpoint_every", "skin",
                   "threads", "route"});
  run.reject_unknown_keys();
  auto& p = dem.protocol;
  if (run.has("dt") && run.has("steps_per_collision"))
    run.fail("steps_per_collision", "contradicts dem.dt: give one of dt and steps_per_collision");
  p.steps_per_collision = run.number("steps_per_collision", 50, Range::positive);
  p.gravity = run.number("gravity", 1.0, Range::non_negative);
  p.settle_ke_tol = run.number("settle_ke_tol", 1e-16, Range::positive);
  p.relax_ke_tol = run.number("relax_ke_tol", 1e-16, Range::positive);
  p.force_tol = run.number("force_tol", 1e-6, Range::positive);
  p.max_steps = run.integer("max_steps", 20'000'000, 1);
  // The ramp is part of the relax stage, whose steps max_steps bounds.
  if (dem.load.ramp_steps >= p.max_steps)
    load.fail("ramp_steps", fmt::format("must be less than dem.max_steps = {}", p.max_steps));
  p.check_every = run.integer<int>("check_every", 1000, 1);
  p.checkpoint_every = run.integer("checkpoint_every", 0, 0);
  p.skin = run.number("skin", 0.1 * dem.particle.diameter, Range::positive);
  if (p.skin >= dem.particle.diameter)
    run.fail("skin", fmt::format("must be smaller than the diameter {}", dem.particle.diameter));
  p.threads = run.integer<int>("threads", 0, 0);
  const std::string route = run.choice("route", "dynamics", {"dynamics", "linear", "minimiser", "auto"});
  p.route = route == "dynamics" ? dem::Route::dynamics
            : route == "minimiser" ? dem::Route::minimiser
            : route == "linear" ? dem::Route::linear : dem::Route::automatic;

  const double t_c = dem::collision_time(dem.contact.kn, dem.contact.gamma_n, 0.5 * dem.particle.mass);
  if (run.has("dt")) {
    p.dt = run.number("dt", 0, Range::positive);
  } else {
    if (t_c == 0)
      contact.fail("gamma_n", "the pair contact is overdamped (gamma_n/2 >= sqrt(kn/m_eff): no "
                              "collision time to derive dem.dt from): lower gamma_n or give dem.dt");
    p.dt = t_c / p.steps_per_collision;
  }
  const auto derived = dem::derive(dem);
  if (derived.dt > derived.dt_bound)
    run.fail(run.has("dt") ? "dt" : "steps_per_collision",
             fmt::format("time step {:.6g} exceeds the contact stability bound {:.6g} "
                         "(velocity Verlet, damped central-difference limit)",
                         derived.dt, derived.dt_bound));
}

void read_cg(const std::string& file, const toml::table& root, Scene& scene) {
  TomlSection cg(file, root["cg"].as_table(), "cg",
                 {"omega", "cutoff", "spacing", "base", "layers", "heights", "side_walls",
                  "central_slice", "kinetic", "density", "omega_sweep", "threads"});
  cg.reject_unknown_keys();
  auto& c = scene.cg;
  c.omega = cg.number("omega", 1.0, Range::positive);
  c.cutoff = cg.number("cutoff", 3.0, Range::positive);
  if (c.cutoff < 1.0) cg.fail("cutoff", fmt::format("must be at least 1 (in units of omega; got {})", c.cutoff));
  c.spacing = cg.number("spacing", 0.1, Range::positive);
  c.base = cg.boolean("base", true);
  for (int k : cg.integer_list<int>("layers", 1)) {
    if (k > scene.dem.box.layers)
      cg.fail("layers", fmt::format("layer {} does not exist: the box has {} layers", k, scene.dem.box.layers));
    c.layers.push_back(k);
  }
  c.heights = cg.number_list("heights", Range::any);
  c.side_walls = cg.boolean("side_walls", false);
  c.central_slice = cg.boolean("central_slice", true);
  c.kinetic = cg.boolean("kinetic", false);
  c.density = cg.boolean("density", false);
  c.omega_sweep = cg.number_list("omega_sweep", Range::positive);
  c.threads = cg.integer<int>("threads", 0, 0);
}

fem::WallCondition wall_condition(const std::string& s) {
  return s == "bonded" ? fem::WallCondition::bonded
         : s == "sliding" ? fem::WallCondition::sliding : fem::WallCondition::automatic;
}

// fem.accuracy (docs/fem.md "Error model"): the element and the sizes of
// the measured mesh family that meet it with the fewest unknowns, for the
// formulation the material will be solved in (fem/accuracy_choice.hpp).
void apply_accuracy(const TomlSection& fem, Scene& scene) {
  auto& f = scene.fem;
  const double accuracy = fem.number("accuracy", 0, Range::positive);
  if (!(accuracy < 1))
    fem.fail("accuracy", fmt::format("is a relative error of the base peak and must lie in (0, 1) (got {})", accuracy));
  const auto& c = scene.dem.contact;
  const fem::LatticeParameters lattice = fem::lattice_parameters(c.kn, c.kt, c.mu, scene.dem.particle.diameter);
  fem::FemConfig automatic = f;
  automatic.formulation = fem::Formulation::automatic;
  fem::Formulation solved = fem::Formulation::displacement, unlocked = solved;
  try {
    solved = fem::solved_formulation(f, lattice);
    unlocked = fem::solved_formulation(automatic, lattice);
  } catch (const fem::MaterialError& e) {
    fem.fail("material", e.what());
  }
  const auto d = dem::derive(scene.dem);
  fem::choose_mesh_for_accuracy(f, accuracy, d.lx, d.ly, d.top_height, solved);
  // The model was measured where the displacement formulation does not lock;
  // where "auto" would go mixed, its prediction does not hold.
  if (solved == fem::Formulation::displacement && unlocked == fem::Formulation::mixed)
    scene.warnings.push_back(fmt::format(
        "{}:{}: fem.accuracy's error model holds where the displacement formulation does not lock; this material "
        "is nearly incompressible enough for \"auto\" to go mixed, so the predicted error is not promised with "
        "fem.formulation = \"displacement\"",
        fem.file(), fem.line("accuracy")));
}

// The [fem] table, key by key. Long for the reason read_dem is: one line
// per key of docs/scenes.md's [fem] table, in its order.
void read_fem(const std::string& file, const toml::table& root, Scene& scene) {
  TomlSection fem(file, root["fem"].as_table(), "fem",
                  {"enabled", "material", "E", "nu", "C11", "C12", "C44", "degree", "mesh",
                   "element_size", "load_element_size", "vertical_element_size", "global_refinements",
                   "adaptive_cycles", "load_refinements", "load_radius", "base", "sides", "solver", "tolerance",
                   "max_iterations", "formulation", "accuracy"});
  fem.reject_unknown_keys();
  auto& f = scene.fem;
  f.enabled = fem.boolean("enabled", true);
  const std::string material = fem.choice("material", "isotropic", {"isotropic", "cubic", "lattice"});
  f.material = material == "isotropic" ? fem::Material::isotropic
               : material == "cubic" ? fem::Material::cubic : fem::Material::lattice;
  const bool any_cubic = fem.has("C11") || fem.has("C12") || fem.has("C44");
  if (f.material == fem::Material::cubic) {
    for (const char* k : {"C11", "C12", "C44"})
      if (!fem.has(k)) fem.fail(k, "is required by fem.material = \"cubic\"");
    f.c11 = fem.number("C11", 0);
    f.c12 = fem.number("C12", 0);
    f.c44 = fem.number("C44", 0);
    // Eigenvalues of the cubic stiffness (Kelvin form): C11+2C12, C11-C12 (x2), 2C44 (x3).
    const double l1 = f.c11 + 2 * f.c12, l2 = f.c11 - f.c12, l3 = 2 * f.c44;
    if (!(l1 > 0 && l2 > 0 && l3 > 0))
      fem.fail(l1 <= 0 ? "C12" : l2 <= 0 ? "C11" : "C44",
               fmt::format("the cubic stiffness is not positive definite: eigenvalues "
                           "C11+2C12 = {:.6g}, C11-C12 = {:.6g} (twice), 2 C44 = {:.6g} (three times)",
                           l1, l2, l3));
  } else if (any_cubic) {
    fem.fail(fem.has("C11") ? "C11" : fem.has("C12") ? "C12" : "C44",
             fmt::format("contradicts fem.material = \"{}\": cubic constants need material = \"cubic\"", material));
  }
  if (f.material != fem::Material::isotropic && (fem.has("E") || fem.has("nu")))
    fem.fail(fem.has("E") ? "E" : "nu",
             fmt::format("contradicts fem.material = \"{}\": E and nu belong to the isotropic material", material));
  f.youngs_modulus = fem.number("E", 1.0, Range::positive);
  // Moduli the solver can represent: the stiffness matrix (~E d) and the
  // displacements (~F / (E d)) stay far inside double precision.
  auto well_posed_modulus = [&](const char* key, double v) {
    if (fem.has(key) && !(std::fabs(v) >= min_modulus && std::fabs(v) <= max_modulus))
      fem.fail(key, fmt::format("= {:g} mg/d^2 is an ill-posed material: moduli must lie within [{:g}, {:g}] (the "
                                "stiffness matrix or the displacements would overflow or underflow)",
                                v, min_modulus, max_modulus));
  };
  well_posed_modulus("E", f.youngs_modulus);
  well_posed_modulus("C11", f.c11);
  well_posed_modulus("C44", f.c44);
  if (f.c12 != 0) well_posed_modulus("C12", f.c12);
  f.poisson_ratio = fem.number("nu", 0.25);
  if (!(f.poisson_ratio > -1.0 && f.poisson_ratio < 0.5))
    fem.fail("nu", fmt::format("must lie in (-1, 0.5) for a positive-definite isotropic solid (got {})", f.poisson_ratio));
  // fem.accuracy chooses the element and the mesh (applied at the end, once
  // the material and the load radius are known): no key may set them too.
  if (fem.has("accuracy"))
    for (const char* k : fem_keys_chosen_by_accuracy)
      if (fem.has(k))
        fem.fail(k, fmt::format("contradicts fem.accuracy (line {}), which chooses the element and the mesh "
                                "from the error model (docs/fem.md): give either the accuracy or the sizes",
                                fem.line("accuracy")));
  f.degree = fem.integer<int>("degree", 1, 1);
  if (f.degree > 2) fem.fail("degree", fmt::format("must be 1 or 2 (got {})", f.degree));
  // fem.degree is the displacement formulation's; the mixed one is always
  // Taylor-Hood Q2-Q1 (fem/formulation.hpp).
  const std::string formulation = fem.choice("formulation", "auto", {"auto", "displacement", "mixed"});
  f.formulation = formulation == "mixed" ? fem::Formulation::mixed
                  : formulation == "displacement" ? fem::Formulation::displacement : fem::Formulation::automatic;
  f.mesh = fem.choice("mesh", "gmsh", {"gmsh", "dealii"}) == "gmsh" ? fem::MeshSource::gmsh
                                                                    : fem::MeshSource::dealii;
  f.element_size = fem.number("element_size", 1.0, Range::positive);
  f.load_element_size = fem.number("load_element_size", 0.25, Range::positive);
  if (f.load_element_size > f.element_size)
    fem.fail("load_element_size", fmt::format("must not exceed fem.element_size = {}", f.element_size));
  f.vertical_element_size = fem.number("vertical_element_size", 0.0, Range::non_negative);
  f.global_refinements = fem.integer<int>("global_refinements", 0, 0);
  f.adaptive_cycles = fem.integer<int>("adaptive_cycles", 0, 0);
  f.load_refinements = fem.integer<int>("load_refinements", 0, 0);
  f.load_radius = fem.number("load_radius", 0.5 * scene.dem.particle.diameter, Range::positive);
  const auto derived = dem::derive(scene.dem);
  if (2 * f.load_radius >= std::min(derived.lx, derived.ly))
    fem.fail("load_radius", fmt::format("the load disc does not fit on the {:.4g} x {:.4g} box top",
                                        derived.lx, derived.ly));
  f.base = wall_condition(fem.choice("base", "auto", {"auto", "bonded", "sliding"}));
  f.sides = wall_condition(fem.choice("sides", "auto", {"auto", "bonded", "sliding"}));
  const std::string solver = fem.choice("solver", "auto", {"auto", "cg-amg", "direct"});
  f.solver = solver == "cg-amg" ? fem::Solver::cg_amg
             : solver == "direct" ? fem::Solver::direct : fem::Solver::automatic;
  f.tolerance = fem.number("tolerance", 1e-10, Range::positive);
  if (f.tolerance >= 1) fem.fail("tolerance", fmt::format("must be below 1 (got {})", f.tolerance));
  f.max_iterations = fem.integer<int>("max_iterations", 10000, 1);
  if (fem.has("accuracy")) apply_accuracy(fem, scene);
  // Locking concerns the displacement formulation only ("auto" is mixed
  // there); said once the degree is known (fem.accuracy chooses it).
  if (fem::displacement_near_incompressible(f))
    scene.warnings.push_back(fmt::format(
        "{}:{}: fem.nu = {} is near 0.5: {}", file, fem.line("nu"), f.poisson_ratio,
        f.degree == 1 ? "Q1 elements lock; use fem.formulation = \"mixed\" (or \"auto\")"
                      : "Q2 locks less than Q1 but still loses accuracy (bench/fem, 100 d box: base stress "
                        "3.8% off at nu = 0.45, 20% at 0.49, 157% at 0.499); fem.formulation = \"mixed\" does not lock"));
}

void read_compare(const std::string& file, const toml::table& root, Scene& scene) {
  TomlSection cmp(file, root["compare"].as_table(), "compare",
                  {"plane", "fit_depth", "profile_bin", "four_fold_threshold", "report"});
  cmp.reject_unknown_keys();
  auto& c = scene.compare;
  c.plane = cmp.string("plane", "base");
  if (c.plane != "base") {
    int k = 0;
    if (c.plane.rfind("layer:", 0) != 0 || std::sscanf(c.plane.c_str() + 6, "%d", &k) != 1 ||
        k < 1 || k > scene.dem.box.layers)
      cmp.fail("plane", fmt::format("expected \"base\" or \"layer:K\" with K in 1..{} (got \"{}\")",
                                    scene.dem.box.layers, c.plane));
  }
  c.fit_depth = cmp.choice("fit_depth", "geometry", {"geometry", "free"}) == "geometry"
                    ? compare::FitDepth::geometry : compare::FitDepth::free;
  c.profile_bin = cmp.number("profile_bin", 0.1, Range::positive);
  c.four_fold_threshold = cmp.number("four_fold_threshold", 0.1, Range::positive);
  c.report = cmp.boolean("report", true);

  TomlSection out(file, root["output"].as_table(), "output", {"vtk", "contact_network"});
  out.reject_unknown_keys();
  scene.output.vtk = out.boolean("vtk", true);
  scene.output.contact_network = out.boolean("contact_network", true);
}

// Every stage's estimated work within the memory limit (app/budget.hpp), or
// a refusal naming the key that drives the largest item and its line.
void check_budget(const std::string& file, const toml::table& root, const Scene& scene) {
  const double limit = memory_limit();
  for (const auto& stage : estimate_stages(scene)) {
    if (stage.bytes() <= limit) continue;
    const WorkItem& item = stage.largest();
    std::string key = item.key;
    // The particle count follows from whichever box key the file gives.
    if (key == "box.layers")
      for (const char* k : {"box.layers", "box.n", "box.nx", "box.ny"})
        if (root.at_path(k)) {
          key = k;
          break;
        }
    const auto dot = key.find('.');
    const std::string table = key.substr(0, dot), name = key.substr(dot + 1);
    TomlSection where(file, root[table].as_table(), table, {}, 1);
    where.fail(name, fmt::format("the {} stage would need about {:.3g} {} and {} of memory, more than the {} {}",
                                 stage.stage, item.count, item.quantity, format_bytes(stage.bytes()),
                                 format_bytes(limit),
                                 memory_limit_is_set() ? "allowed by --max-memory" : "this machine has"));
  }
}

Scene parse_table(const toml::table& root, const std::string& file) {
  TomlSection top(file, &root, "",
                  {"name", "particles", "contact", "walls", "box", "load", "dem", "cg", "fem",
                   "compare", "output"},
                  1);
  top.reject_unknown_keys();
  for (const char* t : {"particles", "contact", "walls", "box", "load", "dem", "cg", "fem", "compare", "output"})
    top.table(t);  // a scalar where a table belongs is a type error
  Scene scene;
  scene.source = file;
  scene.name = top.string("name", "scene");
  read_dem(file, root, scene);
  read_cg(file, root, scene);
  read_fem(file, root, scene);
  read_compare(file, root, scene);
  check_budget(file, root, scene);
  return scene;
}

}  // namespace

Scene parse_scene_string(std::string_view text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw SceneError(source_name, static_cast<int>(e.source().begin.line), "",
                     fmt::format("TOML syntax error: {}", e.description()));
  }
  return parse_table(root, source_name);
}

Scene parse_scene_file(const std::string& path) {
  if (std::filesystem::is_directory(path))
    throw SceneError(path, 0, "", "is a directory, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, 0, "", fmt::format("cannot read the scene file ({})", std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneError(path, 0, "", "cannot read the scene file");
  return parse_scene_string(text.str(), path);
}

}  // namespace cvd::app
