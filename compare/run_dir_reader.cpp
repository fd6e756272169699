#include "compare/run_dir_reader.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "compare/run_dir_io.hpp"

namespace cvd::compare {
namespace fs = std::filesystem;

const std::vector<std::string> fem_variants = {"fem", "fem_lattice", "fem_fitted"};

namespace {
const char* side_names[] = {"side_xlo", "side_xhi", "side_ylo", "side_yhi"};

// (sigma_xx + sigma_yy)/2 of a stress table, with the wall's in-plane
// coordinate; and the mean of the wall-normal component.
void side_values(const Table& t, const std::string& name, std::vector<double>* a, std::vector<double>* z,
                 std::vector<double>* px, std::vector<double>* py, std::vector<double>& v,
                 double* normal_mean = nullptr) {
  const auto &x = t.column("x"), &y = t.column("y"), &zz = t.column("z");
  const auto &sxx = t.column("s_xx"), &syy = t.column("s_yy");
  v.resize(t.rows());
  for (std::size_t i = 0; i < t.rows(); ++i) v[i] = 0.5 * (sxx[i] + syy[i]);
  if (normal_mean) {
    const auto& n = (name == "side_xlo" || name == "side_xhi") ? sxx : syy;
    double sum = 0;
    for (double value : n) sum += value;
    *normal_mean = sum / static_cast<double>(n.size());
  }
  if (a) {
    const bool x_wall = name == "side_xlo" || name == "side_xhi";
    *a = x_wall ? y : x;
    *z = zz;
    *px = x;
    *py = y;
  }
}
// A 3-vector at json[keys...], or nullopt where the file or the entry is absent.
std::optional<Vec3> vector_at(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 3) return std::nullopt;
  Vec3 v{};
  for (std::size_t a = 0; a < 3; ++a) {
    if (!j[a].is_number()) return std::nullopt;
    v[a] = j[a].get<double>();
  }
  return v;
}

// dem/summary.json wall_forces.<wall>: final - initial (the response).
std::optional<Vec3> wall_force_response(const fs::path& summary, const std::string& wall) {
  if (!fs::exists(summary)) return std::nullopt;
  const nlohmann::json j = read_json(summary.string());
  if (!j.contains("wall_forces") || !j["wall_forces"].contains(wall)) return std::nullopt;
  const auto fin = vector_at(j["wall_forces"][wall].value("final", nlohmann::json()));
  const auto ini = vector_at(j["wall_forces"][wall].value("initial", nlohmann::json()));
  if (!fin || !ini) return std::nullopt;
  return Vec3{(*fin)[0] - (*ini)[0], (*fin)[1] - (*ini)[1], (*fin)[2] - (*ini)[2]};
}

// fem*/summary.json reaction_force.<wall>.
std::optional<Vec3> support_reaction(const fs::path& summary, const std::string& wall) {
  if (!fs::exists(summary)) return std::nullopt;
  const nlohmann::json j = read_json(summary.string());
  if (!j.contains("reaction_force") || !j["reaction_force"].contains(wall)) return std::nullopt;
  return vector_at(j["reaction_force"][wall]);
}
// The table's rows against the points of the grid it samples.
Table on_grid(Table t, const RunDirLayout& L, const std::string& grid) {
  const auto it = L.grid_points.find(grid);
  if (it != L.grid_points.end() && t.rows() != it->second)
    throw InputFileError(fmt::format("{}: {} rows, but the scene's {} grid has {} points (a cut file, or one "
                                     "written for another scene)", t.path, t.rows(), grid, it->second));
  return t;
}

// The DEM side (coarse-grained): the plane map, the base force map, the side
// walls' maps and wall forces, and the slice displacement where written.
void read_dem_maps(const RunDirLayout& L, ComparisonInput& in) {
  const fs::path dir(L.dir);
  {
    const Table t = on_grid(read_table((dir / "cg" / (L.plane_grid + ".csv")).string(), stress_columns), L,
                             L.plane_grid);
    in.plane.dem = stress_map(t, "s_zz", &in.plane.z);
  }
  {
    const Table t = on_grid(read_table((dir / "cg" / "base_force.csv").string(), {"x", "y", "f_z"}), L, "base");
    in.base_force.dem = ScalarMap{t.column("x"), t.column("y"), t.column("f_z")};
  }
  if (L.side_walls)
    for (const char* s : side_names) {
      SideMaps side;
      side.name = s;
      const Table t = on_grid(read_table((dir / "cg" / (std::string(s) + ".csv")).string(), stress_columns), L, s);
      std::vector<double> v;
      double normal = 0;
      side_values(t, s, &side.a, &side.z, &side.px, &side.py, v, &normal);
      side.dem = v;
      side.dem_normal_mean = normal;
      side.dem_wall_force = wall_force_response(dir / "dem" / "summary.json", std::string(s).substr(5));
      in.sides.push_back(side);
    }
  const fs::path dem_u = dir / "cg" / "slice_y0_displacement.csv";
  if (fs::exists(dem_u)) in.slice_displacement["dem"] = displacements(read_table(dem_u.string(), displacement_columns));
}

// FEM variant v's side-wall maps (in DIR/v), on the points of the DEM's.
void read_fem_side_walls(const fs::path& fd, const std::string& v, ComparisonInput& in) {
  for (SideMaps& side : in.sides) {
    const Table t = read_table((fd / (side.name + ".csv")).string(), stress_columns);
    std::vector<double> vals;
    double normal = 0;
    side_values(t, side.name, nullptr, nullptr, nullptr, nullptr, vals, &normal);
    side.fem_normal_mean[v] = normal;
    if (const auto r = support_reaction(fd / "summary.json", side.name.substr(5))) side.fem_reaction[v] = *r;
    if (vals.size() != side.z.size())
      throw InputFileError(
          fmt::format("{}: {} points, the CG wall map has {}", t.path, vals.size(), side.z.size()));
    side.fem[v] = vals;
    const fs::path side_smoothed = fd / ("smoothed_" + side.name + ".csv");
    if (fs::exists(side_smoothed)) {
      const Table ts = read_table(side_smoothed.string(), stress_columns);
      side_values(ts, side.name, nullptr, nullptr, nullptr, nullptr, vals, &normal);
      side.fem_smoothed_normal_mean[v] = normal;
      if (vals.size() != side.z.size())
        throw InputFileError(
            fmt::format("{}: {} points, the CG wall map has {}", ts.path, vals.size(), side.z.size()));
      side.fem_smoothed[v] = vals;
    }
  }
}

// FEM variant v (DIR/v): its plane map (and its smoothed copy), base
// tractions and reactions, slice displacement and side-wall maps.
void read_fem_variant(const RunDirLayout& L, const std::string& v, ComparisonInput& in) {
  const fs::path fd = fs::path(L.dir) / v;
  double z = 0;
  in.plane.fem[v] = stress_map(
      on_grid(read_table((fd / (L.plane_grid + ".csv")).string(), stress_columns), L, L.plane_grid), "s_zz", &z);
  if (std::abs(z - in.plane.z) > 1e-6)
    throw InputFileError(fmt::format("{}: plane at z = {} but the CG plane is at z = {}",
                                     (fd / (L.plane_grid + ".csv")).string(), z, in.plane.z));
  const fs::path smoothed = fd / ("smoothed_" + L.plane_grid + ".csv");
  if (fs::exists(smoothed)) {
    double zs = 0;
    in.plane.fem_smoothed[v] = stress_map(read_table(smoothed.string(), stress_columns), "s_zz", &zs);
    if (std::abs(zs - in.plane.z) > 1e-6 || in.plane.fem_smoothed[v].size() != in.plane.fem[v].size())
      throw InputFileError(fmt::format("{}: not the points of {}", smoothed.string(),
                                       (fd / (L.plane_grid + ".csv")).string()));
  }
  // f_z (the nodal reactions) where written; older files have t_z only.
  const Table bt =
      read_table_one_of((fd / "base_traction.csv").string(), base_traction_headers);
  in.base_force.fem[v] = ScalarMap{bt.column("x"), bt.column("y"), bt.column("t_z")};
  if (bt.columns.size() == 4)
    in.base_force.fem_reactions[v] = PointForces{bt.column("x"), bt.column("y"), bt.column("f_z")};
  in.slice_displacement[v] =
      displacements(read_table((fd / "slice_y0_displacement.csv").string(), displacement_columns));
  if (L.side_walls) read_fem_side_walls(fd, v, in);
}

}  // namespace

ComparisonInput read_comparison_input(const RunDirLayout& L, const ComparisonSettings& settings) {
  ComparisonInput in;
  in.settings = settings;
  const fs::path dir(L.dir);
  in.plane.plane = L.plane_grid;
  read_dem_maps(L, in);
  // The FEM variants present.
  if (L.fem_required && !fs::is_directory(dir / "fem"))
    throw InputFileError(fmt::format("{}: missing (the scene has fem.enabled = true; run `cvd fem`)",
                                     (dir / "fem" / (L.plane_grid + ".csv")).string()));
  for (const std::string& v : fem_variants)
    if (fs::is_directory(dir / v)) read_fem_variant(L, v, in);
  return in;
}

std::optional<Verdict> write_comparison(const std::string& out_dir, const ComparisonResult& r, RunRecord run,
                                        PartClock* clock) {
  const fs::path out(out_dir);
  fs::create_directories(out);
  std::map<std::string, TableFile> files;
  {
    const PartClock::Scope writing(clock, "writing");
    for (const OutputTable& t : r.tables) {
      write_table((out / (t.name + ".csv")).string(), t.columns, t.data);
      files[t.name] = {"compare/" + t.name + ".csv", t.columns};
    }
  }
  if (clock) run.timings_seconds.compare_parts = clock->seconds();
  std::optional<Verdict> verdict = judge(continuum_misfits(r.metrics, run), run);
  const MetricsFile m{r.metrics, std::move(run), std::move(files), std::move(verdict)};
  write_text_atomically((out / "metrics.json").string(), nlohmann::json(m).dump(2) + "\n");
  return m.verdict;
}

}  // namespace cvd::compare
