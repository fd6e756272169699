// `cvd lammps SCENE -o DIR`: write a LAMMPS input deck of the scene (in.cvd,
// data.cvd) that runs the same protocol with Debian's lmp:
//   cd DIR && lmp -in in.cvd     or     mpirun -np 2 lmp -in in.cvd
// and DIR/scene.resolved.toml (the run directory contract's scene), so that
// `cvd cg DIR` on the LAMMPS run finds the scene it was made from.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/errors.hpp"
#include "app/scene.hpp"
#include "app/warnings.hpp"
#include "common/atomic_file.hpp"
#include "dem/lammps_deck.hpp"
#include "dem/packing.hpp"

namespace cvd::app {
namespace {

namespace fs = std::filesystem;

void write_resolved_scene(const fs::path& dir, const Scene& scene) {
  write_text_atomically((dir / "scene.resolved.toml").string(), resolved_scene_toml(scene));
}

bool registered = register_command(
    {"lammps", "Write a LAMMPS input deck of the scene's DEM stage", 31,
     [](CLI::App& sub) -> std::function<int()> {
       auto scene_path = std::make_shared<std::string>();
       auto out = std::make_shared<std::string>();
       auto steps = std::make_shared<long long>(0);
       sub.add_option("scene", *scene_path, "Scene file (TOML)")->required();
       sub.add_option("--steps", *steps,
                      "Instead of the protocol: run this many steps from rest and dump the final state "
                      "(benchmarks, trajectory checks)");
       sub.add_option("-o,--output", *out, "Directory for in.cvd, data.cvd and scene.resolved.toml")->required()
           ->check(output_directory());
       return [scene_path, out, steps] {
         const Scene scene = parse_scene_file(*scene_path);
         print_warnings(scene.warnings);
         dem::LammpsDeckOptions o;
         o.kind = *steps > 0 ? dem::LammpsDeckOptions::Kind::steps : dem::LammpsDeckOptions::Kind::protocol;
         o.steps = *steps;
         o.loaded = dem::loaded_particles(scene.dem.box, scene.dem.load.particles);
         try {
           dem::write_lammps_deck(*out, scene.dem, dem::fcc_packing(scene.dem), o);
           write_resolved_scene(*out, scene);
         } catch (const RunFailure&) {
           throw;
         } catch (const std::exception& e) {
           throw RunFailure(e.what());
         }
         fmt::print("wrote {}/{}, {}/{} and {}/scene.resolved.toml\nrun: cd {} && lmp -in {}\n", *out,
                    dem::lammps_input_name, *out, dem::lammps_data_name, *out, *out, dem::lammps_input_name);
         return 0;
       };
     }});

}  // namespace
}  // namespace cvd::app
