// `cvd check SCENE`: validate a scene and print the resolved settings and the
// numbers derived from them (docs/model.md §1-§2). Writes nothing.
#include <fmt/format.h>

#include <iostream>

#include "app/budget.hpp"
#include "app/command_registry.hpp"
#include "app/scene.hpp"
#include "app/warnings.hpp"
#include "dem/derived.hpp"

namespace cvd::app {
namespace {

void print_derived(const Scene& scene) {
  const auto n = dem::derive(scene.dem);
  const auto& b = scene.dem.box;
  fmt::print("# Derived numbers\n");
  fmt::print("particles             {}  ({} x {} lattice constants, {} layers; {} in the top layer)\n",
             n.particles, b.nx, b.ny, b.layers, n.top_layer);
  if (n.vacancies > 0)
    fmt::print("vacancies             {} of {} sites (box.vacancy_fraction = {:g}, vacancy_seed = {})\n", n.vacancies,
               n.particles + n.vacancies, b.vacancy_fraction, b.vacancy_seed);
  const auto& size = scene.dem.particle.size;
  if (size.spread > 0)
    fmt::print("diameters             mean d, spread {:g} ({}, size_seed = {}), from {:.6g} d to {:.6g} d; sites "
               "{:.6g} d apart\n",
               size.spread, size.distribution == dem::SizeDistribution::gaussian ? "gaussian" : "uniform", size.seed,
               dem::smallest_diameter(scene.dem.particle), n.site_diameter, n.site_diameter);
  fmt::print("lattice constant      {:.6g} d\n", n.lattice_constant);
  fmt::print("box (inner)           {:.6g} d x {:.6g} d, base centred on x = y = 0\n", n.lx, n.ly);
  fmt::print("top centres at        z = {:.6g} d (packing height {:.6g} d)\n", n.top_height,
             n.packing_height);
  fmt::print("collision time pair   t_c = {:.6g} sqrt(d/g)  (m_eff = m/2)\n", n.t_c_pair);
  fmt::print("collision time wall   t_c = {:.6g} sqrt(d/g)  (m_eff = m)\n", n.t_c_wall);
  fmt::print("restitution pair      e = {:.6g}\n", n.e_pair);
  fmt::print("restitution wall      e = {:.6g}\n", n.e_wall);
  fmt::print("time step             dt = {:.6g} sqrt(d/g)  (t_c/dt = {:.4g})\n", n.dt,
             n.t_c_pair > 0 ? n.t_c_pair / n.dt : 0.0);
  fmt::print("stability bound       dt_max = {:.6g}  (dt/dt_max = {:.4g})\n", n.dt_bound,
             n.dt_over_bound);
  fmt::print("load                  {:.6g} mg shared by {} top particle(s)\n",
             scene.dem.load.force, scene.dem.load.particles);
  fmt::print("\n# Work estimate (each stage within {})\n", format_bytes(memory_limit()));
  for (const auto& stage : estimate_stages(scene)) {
    std::string what;
    for (const auto& i : stage.items) what += fmt::format("{}{:.3g} {}", what.empty() ? "" : ", ", i.count, i.quantity);
    fmt::print("{:<21s} {}; about {}\n", stage.stage, what, format_bytes(stage.bytes()));
  }
}

bool registered = register_command(
    {"check", "Validate a scene; print the resolved settings and derived numbers", 10,
     [](CLI::App& sub) -> std::function<int()> {
       auto path = std::make_shared<std::string>();
       sub.add_option("scene", *path, "Scene file (TOML)")->required();
       return [path] {
         const Scene scene = parse_scene_file(*path);
         print_warnings(scene.warnings);
         std::cout << resolved_scene_toml(scene) << "\n";
         print_derived(scene);
         return 0;
       };
     }});

}  // namespace
}  // namespace cvd::app
