#pragma once
// The FEM's text outputs in the run directory (docs/design.md): sampled stress
// on the CG grids, the slice displacement, the base traction map and
// fem/summary.json. Each file is written under a temporary name and renamed.
#include <optional>
#include <string>
#include <vector>

#include "fem/elastic_box.hpp"

namespace cvd::fem {

// x,y,z,s_xx,s_yy,s_zz,s_xy,s_xz,s_yz (compression positive).
void write_stress_csv(const std::string& path, const std::vector<Vec3>& points,
                      const std::vector<Stress6>& stress);
// x,y,z,u_x,u_y,u_z.
void write_displacement_csv(const std::string& path, const std::vector<Vec3>& points,
                            const std::vector<Vec3>& displacement);
// x,y,t_z (force per area on the base, compression positive).
void write_base_traction_csv(const std::string& path, const std::vector<BaseTraction>& nodes);

// What the summary records besides the solver report.
struct SummaryInfo {
  std::string scene_hash;      // the scene's content hash (docs/run_directory.md), 16 hex digits
  std::string material;        // isotropic, cubic, lattice
  CubicConstants constants;    // C11, C12, C44 used [mg/d^2]
  // For material = lattice: the contact network the constants stand for.
  std::optional<LatticeParameters> lattice;
  int degree = 1;
  std::string mesh;            // gmsh or dealii
  BoxSize box;
  double load_force = 0, load_radius = 0;
  std::array<std::string, 7> faces;  // condition per BoundaryId
  std::vector<std::string> warnings;
  // What fem.accuracy asked and chose, when it was given.
  std::optional<AccuracyChoice> accuracy;
  // The stage's parts outside the solver (gmsh before it; sampling,
  // averaging, writing, vtu after it), merged with SolveReport::parts.
  PartTimes before_solve, after_solve;
};
void write_summary_json(const std::string& path, const SolveReport& report, const SummaryInfo& info);

}  // namespace cvd::fem
