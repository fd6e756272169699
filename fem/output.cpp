#include "fem/output.hpp"
#include "common/csv_number.hpp"
#include "common/atomic_file.hpp"
#include "common/write_failure.hpp"

#include <cerrno>
#include <fmt/format.h>
#include <fmt/os.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace cvd::fem {
namespace {

// One row of a CSV table (common/csv_number.hpp).
void write_row(std::FILE* f, std::initializer_list<double> values) {
  std::string row;
  append_csv_row(row, values);
  std::fputs(row.c_str(), f);
}

// {part: seconds} in the order the parts ran (nlohmann's ordered_json keeps it).
nlohmann::ordered_json part_seconds(const PartTimes& t, double PartSeconds::*which) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [name, s] : t.parts) j[name] = s.*which;
  return j;
}

}  // namespace

void write_stress_csv(const std::string& path, const std::vector<Vec3>& points,
                      const std::vector<Stress6>& stress) {
  write_atomically(path, [&](std::FILE* f) {
    fmt::print(f, "x,y,z,s_xx,s_yy,s_zz,s_xy,s_xz,s_yz\n");
    for (std::size_t k = 0; k < points.size(); ++k) {
      const auto& p = points[k];
      const auto& s = stress[k];
      write_row(f, {p[0], p[1], p[2], s[0], s[1], s[2], s[3], s[4], s[5]});
    }
  });
}

void write_displacement_csv(const std::string& path, const std::vector<Vec3>& points,
                            const std::vector<Vec3>& u) {
  write_atomically(path, [&](std::FILE* f) {
    fmt::print(f, "x,y,z,u_x,u_y,u_z\n");
    for (std::size_t k = 0; k < points.size(); ++k)
      write_row(f, {points[k][0], points[k][1], points[k][2], u[k][0], u[k][1], u[k][2]});
  });
}

void write_base_traction_csv(const std::string& path, const std::vector<BaseTraction>& nodes) {
  write_atomically(path, [&](std::FILE* f) {
    // t_z = f_z / area; f_z, the node's reaction itself, is what the
    // comparison smooths with the DEM base-force kernel (a point force).
    fmt::print(f, "x,y,t_z,f_z\n");
    for (const auto& n : nodes)
      write_row(f, {n.x, n.y, n.t_z(), n.force_z});
  });
}

void write_summary_json(const std::string& path, const SolveReport& r, const SummaryInfo& info) {
  using nlohmann::json;
  auto vec = [](const Vec3& v) { return json::array({v[0], v[1], v[2]}); };
  json cycles = json::array();
  for (const auto& c : r.cycles)
    cycles.push_back({{"cells", c.cells}, {"dofs", c.dofs}, {"iterations", c.iterations},
                      {"relative_residual", c.residual}, {"setup_seconds", c.setup_seconds},
                      {"assemble_seconds", c.assemble_seconds}, {"solve_seconds", c.solve_seconds}});
  json reactions = json::object();
  for (const unsigned id : support_boundaries) reactions[boundary_names[id]] = vec(r.reaction[id]);
  json faces = json::object();
  for (unsigned id = BoundaryId::base; id <= BoundaryId::top; ++id) faces[boundary_names[id]] = info.faces[id];
  const auto& last = r.cycles.back();
  PartTimes all_parts = info.before_solve;
  all_parts.add(r.parts);
  all_parts.add(info.after_solve);
  // Force balance: the supports' vertical reactions carry F_app.
  const double balance = std::abs(r.total_reaction[2] - info.load_force) / info.load_force;
  json j = {
      {"scene_hash", info.scene_hash},
      {"material", info.material},
      {"C11", info.constants.c11}, {"C12", info.constants.c12}, {"C44", info.constants.c44},
      {"degree", info.degree},
      {"formulation", r.formulation},
      {"elements", r.elements},
      {"mesh", info.mesh},
      {"box", {{"lx", info.box.lx}, {"ly", info.box.ly}, {"height", info.box.height},
               {"height_is", "height of the DEM load point (top particle centres) above the base"}}},
      {"load", {{"force", info.load_force}, {"radius", info.load_radius}, {"disc_area", r.load_area},
                {"applied", vec(r.applied_load)}}},
      {"faces", faces},
      {"ranks", r.ranks},
      {"solver", r.solver},
      {"cells", last.cells}, {"dofs", last.dofs}, {"iterations", last.iterations},
      {"relative_residual", last.residual},
      {"cycles", cycles},
      {"reaction_force", reactions},
      {"total_reaction_force", vec(r.total_reaction)},
      {"reaction_balance_relative_error", balance},
      {"sign_convention", "stresses and t_z compression positive; reactions are forces of the supports on the solid"},
      // The stage's parts in order; they add up to its wall time (rank 0).
      {"times_seconds", part_seconds(all_parts, &PartSeconds::wall)},
      {"cpu_seconds", part_seconds(all_parts, &PartSeconds::cpu)},
      {"solver_seconds", r.total_seconds},
      {"warnings", info.warnings},
  };
  if (info.lattice) {
    const LatticeParameters& l = *info.lattice;
    j["lattice"] = {{"kn", l.kn}, {"kt", l.kt}, {"contact_kt", l.contact_kt}, {"diameter", l.diameter},
                    {"kt_reason", l.kt_reason},
                    {"zener_ratio", 2 * info.constants.c44 / (info.constants.c11 - info.constants.c12)},
                    {"formula", "affine FCC: C11 = sqrt2 (kn + kt)/d, C12 = (kn - kt)/(sqrt2 d), "
                                "C44 = (kn + kt)/(sqrt2 d)"}};
  }
  if (info.accuracy) {
    const AccuracyChoice& a = *info.accuracy;
    j["accuracy"] = {{"requested", a.requested}, {"predicted_error", a.predicted_error}, {"scale", a.scale},
                     {"limited", a.limited},
                     {"model", "base-peak error against the analytic bonded layer, fem/accuracy.hpp"}};
  }
  write_atomically(path, [&](std::FILE* f) { fmt::print(f, "{}\n", j.dump(2)); });
}

}  // namespace cvd::fem
