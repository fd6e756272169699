// `cvd demo [-o DIR]`: the built-in small frictional scene (scenes/demo.toml,
// 7 x 7 lattice constants, compiled in) end to end: DEM, coarse-graining,
// FEM, comparison and report. Prints the report's path last.
// `cvd demo --print-scene` prints the built-in scene (resolved) and exits,
// so that it can be checked or edited into a scene of one's own.
#include <fmt/format.h>

#include <iostream>

#include "app/command_registry.hpp"
#include "app/compare_stages.hpp"
#include "demo_scene.hpp"

namespace cvd::app {
namespace {

bool registered = register_command(
    {"demo", "Run the built-in small paired scene end to end; prints the report's path", 1,
     [](CLI::App& sub) -> std::function<int()> {
       auto out = std::make_shared<std::string>("cvd_demo");
       auto np = std::make_shared<int>(1);
       auto print_scene = std::make_shared<bool>(false);
       // Listed by --help only once the build has the DEM stage it drives.
       bool has_dem = false;
       for (const auto& c : command_registry()) has_dem = has_dem || c.name == "dem";
       if (!has_dem) sub.group("");
       sub.add_option("-o,--output", *out, "Run directory (default: cvd_demo)")
           ->check(output_directory());
       sub.add_option("--np", *np, "MPI ranks for the FEM stages (mpirun)")->check(CLI::PositiveNumber);
       sub.add_flag("--print-scene", *print_scene, "Print the built-in scene (resolved TOML) and exit");
       return [out, np, print_scene] {
         const Scene scene = parse_scene_string(demo_scene_toml, "<builtin:demo>");
         if (*print_scene) {
           fmt::print("{}\n", resolved_scene_toml(scene));
           return 0;
         }
         PipelineOptions options;
         options.fem_ranks = *np;
         const std::string report = run_pipeline(scene, *out, options);
         fmt::print("{}\n", report);
         return 0;
       };
     }});

}  // namespace
}  // namespace cvd::app
