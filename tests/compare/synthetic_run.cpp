#include "synthetic_run.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <vector>

#include "app/scene.hpp"
#include "common/csv_number.hpp"
#include "compare/base_force_smoothing.hpp"
#include "compare/boussinesq.hpp"
#include "compare/smoothed.hpp"
#include "dem/derived.hpp"

namespace cvd::compare::testing {
namespace fs = std::filesystem;

std::string synthetic_scene_toml(double force, const std::string& name) {
  return fmt::format("name = \"{}\"\n[box]\nn = 3\nlayers = 4\n[load]\nforce = {}\n"
                     "[cg]\nside_walls = true\nspacing = 0.2\n[fem]\nnu = 0.25\n",
                     name, force);
}

namespace {
struct P {
  double x, y, z;
};

// Vertex-centred nodes of [-L/2, L/2] at spacing h (as dem/cg/grid.hpp).
std::vector<double> axis(double lo, double hi, double h) {
  const int n = std::max(1, static_cast<int>(std::lround((hi - lo) / h)));
  std::vector<double> v;
  for (int i = 0; i <= n; ++i) v.push_back(lo + (hi - lo) * i / n);
  return v;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string stress_csv(const std::vector<P>& pts, const std::function<Stress(const P&)>& f) {
  std::string s = "x,y,z,s_xx,s_yy,s_zz,s_xy,s_xz,s_yz\n";
  for (const P& p : pts) {
    const Stress t = f(p);
    append_csv_row(s, {p.x, p.y, p.z, t.xx, t.yy, t.zz, t.xy, t.xz, t.yz});
  }
  return s;
}

Stress scaled(Stress s, double k) {
  s.xx *= k, s.yy *= k, s.zz *= k, s.xy *= k, s.xz *= k, s.yz *= k;
  return s;
}
}  // namespace

void write_synthetic_run(const std::string& dir_s, const SyntheticRun& run) {
  const fs::path dir(dir_s);
  const app::Scene scene = app::parse_scene_string(synthetic_scene_toml(run.force, run.name), "synthetic.toml");
  const std::string hash = app::scene_hash_text(app::scene_hash(scene));
  write(dir / "scene.resolved.toml", app::resolved_scene_toml(scene) + "\n");
  const dem::DerivedNumbers d = dem::derive(scene.dem);
  const double h = scene.cg.spacing, zl = d.top_height, F = run.force;
  const HalfSpace fem_h{F, run.fem_nu, run.fem_g}, dem_h{F, run.dem_nu, run.dem_g};

  std::vector<P> base;
  for (double y : axis(-0.5 * d.ly, 0.5 * d.ly, h))
    for (double x : axis(-0.5 * d.lx, 0.5 * d.lx, h)) base.push_back({x, y, 0.0});
  // The DEM field is built on the partner the comparison uses: the slab ending at the base.
  const SmoothedBoussinesq sb{F, scene.fem.poisson_ratio, scene.cg.omega, zl};
  std::map<long, double> cg_cache;
  auto cg_szz = [&](double r) {
    const long key = std::lround(r * 1e9);
    auto it = cg_cache.find(key);
    if (it == cg_cache.end()) it = cg_cache.emplace(key, smoothed_szz(sb, r, zl)).first;
    return it->second;
  };
  write(dir / "cg" / "base.csv", stress_csv(base, [&](const P& p) {
          Stress s;
          s.zz = run.dem_factor * cg_szz(std::hypot(p.x, p.y));
          return s;
        }));
  // The DEM base-force map: its like partner, Boussinesq at the base
  // smoothed with the base-force kernel (mirrored at the walls), times a factor.
  ScalarMap base_points;
  for (const P& p : base) base_points.x.push_back(p.x), base_points.y.push_back(p.y), base_points.value.push_back(0);
  const PlaneKernel kernel{scene.cg.omega, scene.cg.cutoff, -0.5 * d.lx, 0.5 * d.lx, -0.5 * d.ly, 0.5 * d.ly};
  const ScalarMap bous_cg = smooth_base_field(
      base_points, [&](double x, double y) { return boussinesq_szz(F, std::hypot(x, y), zl); }, kernel);
  std::string bf = "x,y,f_z\n";
  for (std::size_t i = 0; i < base.size(); ++i)
    append_csv_row(bf, {base[i].x, base[i].y, run.dem_base_force_factor * bous_cg.value[i]});
  write(dir / "cg" / "base_force.csv", bf);
  // Trapezoid areas of the base nodes: the FEM's nodal reactions are t_z times them.
  const std::vector<double> ax = axis(-0.5 * d.lx, 0.5 * d.lx, h), ay = axis(-0.5 * d.ly, 0.5 * d.ly, h);
  auto half_at_ends = [](const std::vector<double>& a, std::size_t i) {
    return (a[1] - a[0]) * (i == 0 || i + 1 == a.size() ? 0.5 : 1.0);
  };

  auto point = [&](const P& p) { return boussinesq_stress(fem_h, p.x, p.y, zl - p.z); };
  for (const std::string& v : {std::string("fem"), std::string("fem_lattice")}) {
    const double k = v == "fem" ? 1.0 : run.lattice_factor;
    write(dir / v / "base.csv", stress_csv(base, [&](const P& p) { return scaled(point(p), k); }));
    std::string bt = "x,y,t_z,f_z\n";
    for (std::size_t i = 0; i < base.size(); ++i) {
      const P& p = base[i];
      const double t = k * boussinesq_szz(F, std::hypot(p.x, p.y), zl);
      const double area = half_at_ends(ax, i % ax.size()) * half_at_ends(ay, i / ax.size());
      append_csv_row(bt, {p.x, p.y, t, t * area});
    }
    write(dir / v / "base_traction.csv", bt);
    // Support reactions (on the solid): the x walls push inwards with 0.2 mg, the y walls pull 0.1 mg.
    write(dir / v / "summary.json",
          fmt::format("{{\"scene_hash\": \"{}\", \"material\": \"{}\", \"times_seconds\": {{\"mesh\": 0.5, \"solve_total\": 1.5}},"
                      " \"reaction_force\": {{\"xlo\": [0.2, 0, 0.1], \"xhi\": [-0.2, 0, 0.1],"
                      " \"ylo\": [0, -0.1, 0.1], \"yhi\": [0, 0.1, 0.1]}}}}\n",
                      hash, v == "fem" ? "isotropic" : "lattice"));
  }

  // Side walls: x = +-lx/2 (axes y, z) and y = +-ly/2 (axes x, z), base to the load height.
  const std::vector<double> zs = axis(0.0, zl, h);
  auto side_points = [&](const std::string& name) {
    std::vector<P> pts;
    const bool xwall = name == "side_xlo" || name == "side_xhi";
    const double c = (name == "side_xlo" ? -0.5 * d.lx : name == "side_xhi" ? 0.5 * d.lx
                      : name == "side_ylo" ? -0.5 * d.ly : 0.5 * d.ly);
    for (double z : zs)
      for (double a : axis(-0.5 * (xwall ? d.ly : d.lx), 0.5 * (xwall ? d.ly : d.lx), h))
        pts.push_back(xwall ? P{c, a, z} : P{a, c, z});
    return pts;
  };
  for (const char* side : {"side_xlo", "side_xhi", "side_ylo", "side_yhi"}) {
    const auto pts = side_points(side);
    write(dir / "cg" / (std::string(side) + ".csv"),
          stress_csv(pts, [&](const P& p) { return scaled(point(p), run.dem_side_factor); }));
    for (const char* v : {"fem", "fem_lattice"})
      write(dir / v / (std::string(side) + ".csv"), stress_csv(pts, point));
  }

  // Central slice displacements (points within 0.5 d of the load point left out).
  auto slice = [&](const HalfSpace& hs) {
    std::string s = "x,y,z,u_x,u_y,u_z\n";
    for (double z : zs)
      for (double x : axis(-0.5 * d.lx, 0.5 * d.lx, h)) {
        if (std::hypot(x, zl - z) < 0.5) continue;
        const Displacement u = boussinesq_displacement(hs, x, 0, zl - z);
        append_csv_row(s, {x, 0.0, z, u.x, u.y, u.z});
      }
    return s;
  };
  write(dir / "cg" / "slice_y0_displacement.csv", slice(dem_h));
  write(dir / "fem" / "slice_y0_displacement.csv", slice(fem_h));
  write(dir / "fem_lattice" / "slice_y0_displacement.csv", slice(fem_h));
  // Wall forces (of the packing on the wall): the xlo wall's push grows by 0.3 mg and it carries 0.05 mg more.
  write(dir / "cg" / "summary.json", fmt::format("{{\"scene_hash\": \"{}\", \"seconds\": 3.0}}\n", hash));
  write(dir / "dem" / "summary.json",
        "{\"scene_hash\": \"" + hash + "\", \"wall_seconds\": 12.0, \"lammps_version\": \"29Sep2021\", \"wall_forces\": {\"xlo\": "
        "{\"initial\": [-1.0, 0.0, -2.0], \"final\": [-1.3, 0.0, -2.05]}}}\n");
}

}  // namespace cvd::compare::testing
