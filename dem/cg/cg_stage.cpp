#include "dem/cg/cg_stage.hpp"

#include <stdexcept>

#include "dem/cg/profile.hpp"
#include "dem/cg/samples.hpp"
#include "dem/derived.hpp"

namespace cvd::cg {

CgOptions options_of(const CgConfig& cg) {
  CgOptions o;
  o.omega = cg.omega;
  o.cutoff = cg.cutoff;
  o.kinetic = cg.kinetic;
  o.density = cg.density;
  o.threads = cg.threads;
  return o;
}

std::vector<std::pair<int, Grid>> wall_planes(const CgConfig& cg, const dem::DemConfig& dem) {
  const auto d = dem::derive(dem);
  std::vector<std::pair<int, Grid>> planes;
  planes.emplace_back(0, horizontal_plane("base", 0.0, d.lx, d.ly, cg.spacing));
  if (cg.side_walls) {
    planes.emplace_back(1, plane_at_x("side_xlo", -0.5 * d.lx, d.ly, d.top_height, cg.spacing));
    planes.emplace_back(2, plane_at_x("side_xhi", 0.5 * d.lx, d.ly, d.top_height, cg.spacing));
    planes.emplace_back(3, plane_at_y("side_ylo", -0.5 * d.ly, d.lx, d.top_height, cg.spacing));
    planes.emplace_back(4, plane_at_y("side_yhi", 0.5 * d.ly, d.lx, d.top_height, cg.spacing));
  }
  return planes;
}

SweepRow base_response_measure(const dem::Snapshot& initial, const dem::Snapshot& final_state,
                               const Grid& base, double omega, const CgConfig& cg,
                               const std::function<void(double)>& fraction) {
  CgOptions o = options_of(cg);
  o.on_fraction = fraction;
  o.omega = omega;
  o.kinetic = o.density = false;
  const Samples samples = Samples::of(lattice_of(base));
  const Fields r = response(coarse_grain(final_state, samples, o), coarse_grain(initial, samples, o));
  std::vector<double> szz(r.n);
  for (std::size_t k = 0; k < r.n; ++k) szz[k] = r.stress(k)[2];
  const RadialProfile p = radial_profile(base, szz, cg.spacing);
  SweepRow row;
  row.omega = omega;
  row.peak = profile_peak(p);
  row.width = full_width_half_max(p);
  // Trapezoidal integral over the base.
  const double hu = base.du[0], hv = base.dv[1];
  std::size_t k = 0;
  for (int j = 0; j < base.nv; ++j)
    for (int i = 0; i < base.nu; ++i, ++k) {
      const double wi = (i == 0 || i == base.nu - 1) ? 0.5 : 1.0, wj = (j == 0 || j == base.nv - 1) ? 0.5 : 1.0;
      row.base_integral += wi * wj * hu * hv * szz[k];
    }
  return row;
}

StageResult run_stage(const dem::Snapshot& initial, const dem::Snapshot& final_state, const CgConfig& cg,
                      const dem::DemConfig& dem, const std::function<void(const std::string&)>& progress,
                      const std::function<void(double)>& fraction) {
  if (initial.size() != final_state.size())
    throw std::invalid_argument("initial and final snapshots hold different particle counts");
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  CgOptions opt = options_of(cg);
  opt.on_fraction = fraction;
  StageResult out;
  for (const Grid& g : requested_grids(cg, dem)) {
    const Samples samples = Samples::of(lattice_of(g));
    const std::string points = " (" + std::to_string(g.size()) + " points)";
    say("grid " + g.name + ", initial state" + points);
    Fields ini = coarse_grain(initial, samples, opt);
    say("grid " + g.name + ", final state" + points);
    out.grids.push_back({g, std::move(ini), coarse_grain(final_state, samples, opt)});
  }
  for (const auto& [wall, plane] : wall_planes(cg, dem)) {
    say("wall map " + plane.name);
    out.walls.push_back({wall_force_map(initial, wall, plane, cg.omega, cg.cutoff, cg.threads),
                         wall_force_map(final_state, wall, plane, cg.omega, cg.cutoff, cg.threads)});
  }
  if (!cg.omega_sweep.empty()) {
    const auto d = dem::derive(dem);
    const Grid base = horizontal_plane("base", 0.0, d.lx, d.ly, cg.spacing);
    for (double w : cg.omega_sweep) {
      say("omega sweep: omega = " + std::to_string(w));
      out.sweep.push_back(base_response_measure(initial, final_state, base, w, cg, fraction));
    }
  }
  return out;
}

}  // namespace cvd::cg
