#pragma once
// A FEM stage's outputs at another applied force, by scaling a solved one.
// The box is linear elastic and the load is a traction of total F_app on a
// disc of a fixed radius (docs/model.md §7, docs/fem.md "Reuse across a force
// sweep"): the displacement, the strain, the stress, the tractions and the
// reactions are proportional to F_app, and the mesh does not depend on it.
// So the stage of a scene that differs from a solved one only in load.force
// is that one's, every force-like field times F/F_0.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace cvd::fem {

// Writes into `to` (an empty directory) the FEM stage directory `from`
// scaled by `factor`: every .csv column but the coordinates x, y, z times
// factor (the stresses, the displacements, t_z and f_z), the mesh files as
// they are, and summary.json with its force-like fields scaled (load.force
// set to `force`, load.applied, reaction_force, total_reaction_force), its
// scene_hash set to `scene_hash`, its times replaced by the scaling's own
// and `scaled_from` holding `provenance` with the factor. The ParaView
// solution (solution.pvtu) is not written: summary.json names the one to
// scale. Throws std::runtime_error on a file that does not read or write.
void write_scaled_stage(const std::filesystem::path& from, const std::filesystem::path& to, double factor,
                        double force, const std::string& scene_hash, nlohmann::json provenance);

// Scales every column but x, y, z of the CSV file `from` (a header line,
// then numbers) into `to`, writing each value with 15 significant digits as
// the FEM stage does (fem/output.hpp).
void write_scaled_csv(const std::filesystem::path& from, const std::filesystem::path& to, double factor);

}  // namespace cvd::fem
