#include "compare/comparison.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <algorithm>
#include <numeric>
#include <tuple>

#include "compare/anisotropy.hpp"
#include "compare/base_force_smoothing.hpp"
#include "compare/boussinesq.hpp"
#include "compare/map_smoothing.hpp"
#include "compare/part_clock.hpp"
#include "compare/radial_table.hpp"
#include "compare/smoothed.hpp"

namespace cvd::compare {
namespace {

// The clock of the comparison running on this thread (run_comparison's
// argument), and f() counted towards one of its parts.
thread_local PartClock* active_clock = nullptr;
template <class F>
auto timed(const char* part, F&& f) {
  const PartClock::Scope scope(active_clock, part);
  return f();
}

double inscribed_radius(const ComparisonSettings& s) { return 0.5 * std::min(s.lx, s.ly); }

// Empty (null in metrics.json) for an undefined width: never reached, or not finite.
std::optional<double> width_or_null(double v) { return v > 0 && std::isfinite(v) ? std::optional(v) : std::nullopt; }

// Linear interpolation of profile b at radius r (inside its range).
std::optional<double> profile_at(const Profile& b, double r) {
  if (b.size() == 0 || r < b.r.front() || r > b.r.back()) return std::nullopt;
  for (std::size_t k = 0; k + 1 < b.size(); ++k)
    if (r <= b.r[k + 1]) {
      const double t = (r - b.r[k]) / (b.r[k + 1] - b.r[k]);
      return (1 - t) * b.value[k] + t * b.value[k + 1];
    }
  return b.value.back();
}

// Misfit of profile a against profile b on a's radii within b's range
// (empty where they share none).
OptionalMisfit profile_misfit(const Profile& a, const Profile& b) {
  std::vector<double> va, vb;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (auto v = profile_at(b, a.r[k])) va.push_back(a.value[k]), vb.push_back(*v);
  if (va.empty()) return std::nullopt;
  return timed("fits", [&] { return misfit(va, vb); });
}

AnisotropyMetrics anisotropy_of(const MapShape& s) { return {s.circle, s.anisotropy}; }

// The profiles of a map along the x and y axes and both diagonals, as the
// tables <name>_along_x, _along_y, _along_diagonal (x = y), _along_antidiagonal (x = -y):
// strips half a bin (or half the grid spacing, if larger) either side of each line.
void directional_tables(const std::string& name, const ScalarMap& m, const ComparisonSettings& s,
                        std::vector<OutputTable>& tables) {
  const double bin = s.config.profile_bin, rmax = inscribed_radius(s);
  const double half_width = 0.5 * std::max(bin, map_spacing(m)) * (1 + 1e-6);
  const DirectionalProfiles d = timed("profiles", [&] { return directional_profiles(m, bin, rmax, half_width); });
  for (auto [suffix, p] : {std::pair{"_along_x", &d.x_axis}, std::pair{"_along_y", &d.y_axis},
                           std::pair{"_along_diagonal", &d.diagonal},
                           std::pair{"_along_antidiagonal", &d.antidiagonal}})
    tables.push_back({name + suffix, {"r", "value", "count"},
                      {p->r, p->value, std::vector<double>(p->count.begin(), p->count.end())}});
}

// The references of sigma_zz at one depth, for unit force.
struct References {
  RadialModel point, smoothed, layer;
};

References references(const ComparisonSettings& s, double layer_thickness) {
  References r;
  r.point = [](double rad, double depth) { return boussinesq_szz(1.0, rad, depth); };
  // The packing ends at the base (depth z_load below the load): so does its partner.
  const SmoothedBoussinesq sb{1.0, s.nu, s.omega, s.z_load};
  r.smoothed = [sb](double rad, double depth) { return smoothed_szz(sb, rad, depth); };
  const Layer L{layer_thickness, s.nu, s.base, 1.0, 1.0};
  r.layer = [L](double rad, double depth) {
    return depth >= L.thickness - 1e-12 ? layer_base_szz(L, rad) : layer_szz(L, rad, depth);
  };
  return r;
}

// Everything measured on a map's profile p against its like reference's
// profile ref (unit force, the same points and bins).
// With the map itself, the shape class may be four-fold and the map's
// anisotropy is recorded (compare/anisotropy.hpp).
ProfileMetrics analyse_profiles(const Profile& p, const Profile& ref, const std::string& like_name, double depth,
                                const ComparisonSettings& s, const ScalarMap* map = nullptr) {
  const double rmax = inscribed_radius(s);
  const double w = fwhm(p), w_ref = fwhm(ref), w_formula = boussinesq_fwhm(depth);
  const ForceFit fit = timed("fits", [&] { return fit_force(p, ref); });
  ProfileMetrics j;
  j.reference = like_name;
  j.shape = classify_shape(p);
  j.fwhm = width_or_null(w);
  j.fwhm_reference = width_or_null(w_ref);
  if (w > 0 && w_ref > 0) j.width_ratio = w / w_ref;
  j.fwhm_boussinesq_formula = w_formula;
  if (w > 0) j.width_ratio_formula = w / w_formula;
  j.fitted_force = fit.force;
  j.fitted_force_over_applied = fit.force / s.force;
  j.fit_relative_residual = fit.relative_residual;
  j.fit_depth = depth;
  if (map) {
    const MapShape ms = timed(
        "profiles", [&] { return classify_map(*map, s.config.profile_bin, rmax, 0.02, s.config.four_fold_threshold); });
    j.shape = ms.shape;
    j.anisotropy = anisotropy_of(ms);
  }
  // The reference may not fall to half inside the box (on the demo's base,
  // depth 9.69 d, Boussinesq's half-width 5.5 d exceeds the inscribed radius
  // 5.1 d). Then the widths are compared at three quarters of the maximum.
  if (!(w > 0 && w_ref > 0)) {
    j.width_ratio_null_because =
        fmt::format("the {} profile does not fall to half its maximum within the inscribed radius {:.3g} d",
                    w_ref > 0 ? "measured" : "reference", rmax);
    const double fraction = 0.75, w75 = full_width_at(p, fraction), w75_ref = full_width_at(ref, fraction);
    WidthAtFraction& f = j.width_at_fraction.emplace();
    f.fraction = fraction;
    f.width = width_or_null(w75);
    f.width_reference = width_or_null(w75_ref);
    if (w75 > 0 && w75_ref > 0) f.width_ratio = w75 / w75_ref;
  }
  return j;
}

// The same against a radial model (evaluated on the map's points), with the
// free-depth fit where the settings ask for it.
ProfileMetrics analyse(const ScalarMap& map, const RadialModel& like, const std::string& like_name, double depth,
                       const ComparisonSettings& s, Profile* profile_out) {
  const double bin = s.config.profile_bin, rmax = inscribed_radius(s);
  const Profile p = timed("profiles", [&] { return circular_profile(map, bin, rmax); });
  if (profile_out) *profile_out = p;
  ProfileMetrics j = analyse_profiles(
      p, timed("references", [&] { return model_profile(map, bin, rmax, like, depth); }), like_name, depth, s, &map);
  if (s.config.fit_depth == FitDepth::free) {
    const ForceFit f =
        timed("fits", [&] { return fit_force_free_depth(map, bin, rmax, like, 0.25 * depth, 3.0 * depth); });
    j.free_depth_fit = FreeDepthFit{f.depth, f.force, f.force / s.force, f.relative_residual};
  }
  return j;
}

OutputTable profile_table(const std::string& name, const Profile& p) {
  return {name, {"r", "value", "count"}, {p.r, p.value, std::vector<double>(p.count.begin(), p.count.end())}};
}

// Reference maps on the points of a map: point Boussinesq, coarse-grained
// Boussinesq, layer; each scaled to F_app.
OutputTable reference_map(const std::string& name, const ScalarMap& points, const References& refs, double depth,
                          const ComparisonSettings& s, bool with_smoothed) {
  double reach = 0;
  for (std::size_t i = 0; i < points.size(); ++i) reach = std::max(reach, std::hypot(points.x[i], points.y[i]));
  const double h = 0.025;
  OutputTable t{name, {"x", "y", "boussinesq", "layer"}, {points.x, points.y}};
  auto column = [&](const RadialModel& m) {
    const PartClock::Scope scope(active_clock, "references");
    const RadialTable table([&](double r) { return s.force * m(r, depth); }, reach, h);
    return timed("references", [&] { return sample_radial(points, [&](double r) { return table(r); }); }).value;
  };
  t.data.push_back(column(refs.point));
  t.data.push_back(column(refs.layer));
  if (with_smoothed) {
    t.columns.push_back("boussinesq_cg");
    t.data.push_back(column(refs.smoothed));
  }
  return t;
}

// Long: the DEM and each FEM source share the references, profile points and DEM profile built at the top; split, each step would take them all as arguments.
PlaneMetrics analyse_plane(const ComparisonInput& in, ComparisonResult& out) {
  const ComparisonSettings& s = in.settings;
  const PlaneMaps& pm = in.plane;
  const double depth = s.z_load - pm.z;
  const References refs = references(s, s.z_load);
  PlaneMetrics j{pm.plane, pm.z, depth, boussinesq_fwhm(depth), std::nullopt, std::nullopt};
  const ScalarMap* points = pm.dem ? &*pm.dem : (pm.fem.empty() ? nullptr : &pm.fem.begin()->second);
  if (!points) return j;
  const double bin = s.config.profile_bin, rmax = inscribed_radius(s);

  // The references themselves, profiled on the same points.
  std::map<std::string, ReferenceShape>& jr = j.references.emplace();
  for (auto [name, model] : {std::pair{"boussinesq", refs.point}, std::pair{"boussinesq_cg", refs.smoothed},
                             std::pair{"layer", refs.layer}}) {
    const Profile p = timed("references", [&] { return model_profile(*points, bin, rmax, model, depth); });
    Profile scaled = p;
    for (double& v : scaled.value) v *= s.force;
    out.tables.push_back(profile_table("profile_" + pm.plane + "_" + name, scaled));
    jr[name] = {width_or_null(fwhm(p)), classify_shape(scaled)};
  }
  OutputTable ref_map = reference_map("reference_" + pm.plane, *points, refs, depth, s, true);
  // The layer averaged with the DEM's CG kernel in 3-D (nothing below the
  // base or above the load point): the like partner of the coarse-grained
  // DEM map. The column "layer" stays the point field.
  const auto layer_cg = timed("kernel_averaging", [&] { return kernel_average_axisymmetric(
      *points, pm.z, [&](double r, double z) { return s.force * refs.layer(r, s.z_load - z); }, s.omega,
      s.cutoff, 0.0, s.z_load); });
  if (layer_cg) {
    ref_map.columns.push_back("layer_cg");
    ref_map.data.push_back(layer_cg->value);
    const Profile p = timed("profiles", [&] { return circular_profile(*layer_cg, bin, rmax); });
    out.tables.push_back(profile_table("profile_" + pm.plane + "_layer_cg", p));
    jr["layer_cg"] = {width_or_null(fwhm(p)), classify_shape(p)};
  }
  out.tables.push_back(ref_map);
  auto ref_column = [&](const std::string& c) {
    for (std::size_t i = 0; i < ref_map.columns.size(); ++i)
      if (ref_map.columns[i] == c) return with_values(*points, ref_map.data[i]);
    return *points;
  };

  std::map<std::string, PlaneSourceMetrics>& sources = j.sources.emplace();
  Profile dem_profile;
  if (pm.dem) {
    PlaneSourceMetrics d;
    d.profile = analyse(*pm.dem, refs.smoothed, "boussinesq_cg", depth, s, &dem_profile);
    d.misfit = {{"boussinesq_cg", timed("fits", [&] { return misfit(*pm.dem, ref_column("boussinesq_cg")); })},
                {"boussinesq", timed("fits", [&] { return misfit(*pm.dem, ref_column("boussinesq")); })},
                {"layer_point", timed("fits", [&] { return misfit(*pm.dem, ref_column("layer")); })}};
    if (layer_cg) (*d.misfit)["layer_cg"] = timed("fits", [&] { return misfit(*pm.dem, *layer_cg); });
    // Against the point Boussinesq too (not like with like: for scale only).
    d.point_reference_fit = analyse(*pm.dem, refs.point, "boussinesq", depth, s, nullptr).fitted_force;
    sources["dem"] = d;
    out.tables.push_back(profile_table("profile_" + pm.plane + "_dem", dem_profile));
    directional_tables("profile_" + pm.plane + "_dem", *pm.dem, s, out.tables);
  }
  for (const auto& [name, map] : pm.fem) {
    Profile p;
    PlaneSourceMetrics f;
    f.profile = analyse(map, refs.point, "boussinesq", depth, s, &p);
    if (map.size() == points->size()) {
      f.misfit = {{"boussinesq", timed("fits", [&] { return misfit(map, ref_column("boussinesq")); })},
                  {"layer", timed("fits", [&] { return misfit(map, ref_column("layer")); })}};
    }
    // DEM beside this FEM map averaged with the CG kernel: in 3-D (through
    // depth, nothing below the base) where the FEM stage wrote that map,
    // else in the plane only with the kernel's marginal (older run directories).
    if (pm.dem) {
      const auto it = pm.fem_smoothed.find(name);
      std::optional<ScalarMap> smooth;
      if (it != pm.fem_smoothed.end()) smooth = it->second;
      const bool in_3d = smooth.has_value();
      auto in_plane = timed("kernel_averaging", [&] { return smooth_in_plane(map, s.omega); });
      auto record = [&](std::optional<SmoothedPlaneMetrics>& into, const ScalarMap& m, const std::string& table) {
        Profile ps = timed("profiles", [&] { return circular_profile(m, bin, rmax); });
        const MapShape ms =
            timed("profiles", [&] { return classify_map(m, bin, rmax, 0.02, s.config.four_fold_threshold); });
        into = SmoothedPlaneMetrics{width_or_null(fwhm(ps)), ms.shape, anisotropy_of(ms),
                                    m.size() == pm.dem->size()
                                        ? OptionalMisfit(timed("fits", [&] { return misfit(*pm.dem, m); }))
                                        : std::nullopt,
                                    timed("fits", [&] { return fit_force(dem_profile, ps); }).force};
        out.tables.push_back(profile_table(table, ps));
        directional_tables(table, m, s, out.tables);
      };
      if (in_3d) record(f.smoothed_3d, *smooth, "profile_" + pm.plane + "_" + name + "_smoothed");
      if (in_plane)
        record(f.smoothed_in_plane, *in_plane,
               "profile_" + pm.plane + "_" + name + (in_3d ? "_smoothed_in_plane" : "_smoothed"));
      f.smoothing = in_3d ? "3-D CG kernel (fem/smoothed_<plane>.csv)" : "in-plane only (no 3-D map)";
      f.dem_profile_misfit = profile_misfit(dem_profile, p);
    }
    sources[name] = f;
    out.tables.push_back(profile_table("profile_" + pm.plane + "_" + name, p));
  }
  return j;
}

// Integral of a map over its structured grid (trapezoid via cell areas of the nearest spacing).
double map_integral(const ScalarMap& m) {
  std::vector<double> xs = m.x, ys = m.y;
  std::sort(xs.begin(), xs.end());
  std::sort(ys.begin(), ys.end());
  xs.erase(std::unique(xs.begin(), xs.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }), xs.end());
  ys.erase(std::unique(ys.begin(), ys.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }), ys.end());
  auto weight = [](const std::vector<double>& axis, double v) {
    const auto it = std::lower_bound(axis.begin(), axis.end(), v - 1e-9);
    const std::size_t a = static_cast<std::size_t>(it - axis.begin());
    const std::size_t n = axis.size();
    if (n < 2) return 1.0;
    return 0.5 * ((a + 1 < n ? axis[a + 1] - axis[a] : 0) + (a > 0 ? axis[a] - axis[a - 1] : 0));
  };
  double s = 0;
  for (std::size_t i = 0; i < m.size(); ++i) s += m.value[i] * weight(xs, m.x[i]) * weight(ys, m.y[i]);
  return s;
}

// The base force maps. The DEM's (cg/base_force.csv) is its base contact
// forces smoothed in the plane with the CG kernel and mirrored at the walls
// (compare/base_force_smoothing.hpp); its like partners get exactly that
// smoothing: the FEM's nodal reactions (point forces) and the analytic base
// stresses (Boussinesq at depth H, the layer). The unsmoothed fields are kept
// beside them, labelled not like with like.
// Long: every source's smoothed map and misfit share the references, the in-plane kernel and the DEM map built at the top; split, each step would take them all as arguments.
BaseForceMetrics analyse_base_force(const ComparisonInput& in, ComparisonResult& out) {
  const ComparisonSettings& s = in.settings;
  const BaseForceMaps& b = in.base_force;
  const References refs = references(s, s.z_load);
  const double depth = s.z_load;
  BaseForceMetrics j;
  j.depth = depth;
  const ScalarMap* points = b.dem ? &*b.dem : (b.fem.empty() ? nullptr : &b.fem.begin()->second);
  if (!points) return j;
  const double bin = s.config.profile_bin, rmax = inscribed_radius(s);
  OutputTable ref_map = reference_map("reference_base_force", *points, refs, depth, s, false);

  // The partners smoothed with the DEM map's kernel, on the DEM map's points.
  const PlaneKernel kernel{s.omega, s.cutoff, -0.5 * s.lx, 0.5 * s.lx, -0.5 * s.ly, 0.5 * s.ly};
  const bool can_smooth = b.dem && s.cutoff * s.omega <= std::min(s.lx, s.ly);
  std::optional<ScalarMap> bous_cg, layer_cg;  // unit force
  std::vector<double> bous_cg_scaled, layer_cg_map_scaled;  // F_app
  // The base stresses tabulated in r (unit force) over the box's half-diagonal.
  // Spacing 0.05 d: the 4-point interpolation's h^4 error is ~1e-8 of these
  // fields (scale ~H); every layer node costs a Hankel integral.
  const double reach = 0.5 * std::hypot(s.lx, s.ly) + 0.1;
  const RadialTable tb =
      timed("references", [&] { return RadialTable([&](double r) { return refs.point(r, depth); }, reach, 0.05); });
  const RadialTable tl =
      timed("references", [&] { return RadialTable([&](double r) { return refs.layer(r, depth); }, reach, 0.05); });
  j.references.emplace();
  if (can_smooth) {
    bous_cg = timed("kernel_averaging", [&] { return smooth_radial_base_field(*points, tb, kernel); });
    layer_cg = timed("kernel_averaging", [&] { return smooth_radial_base_field(*points, tl, kernel); });
    for (auto [name, m, v] : {std::tuple{"boussinesq_cg", &*bous_cg, &bous_cg_scaled},
                              std::tuple{"layer_cg", &*layer_cg, &layer_cg_map_scaled}}) {
      *v = m->value;
      for (double& x : *v) x *= s.force;
      ref_map.columns.push_back(name);
      ref_map.data.push_back(*v);
      const ScalarMap scaled = with_values(*points, *v);
      out.tables.push_back(profile_table(std::string("profile_base_force_") + name,
                                         timed("profiles", [&] { return circular_profile(scaled, bin, rmax); })));
      (*j.references)[name] = timed("profiles", [&] { return map_integral(scaled); }) / s.force;
    }
    j.smoothing = fmt::format(
        "the DEM base-force map's own: in-plane Gaussian exp(-R^2/w^2), w = {} d, cut at {} w and renormalised, "
        "mirrored at the box walls; FEM nodal reactions and analytic base stresses smoothed with it",
        s.omega, s.cutoff);
  } else if (b.dem) {
    j.smoothing_skipped_because = "the kernel's reach (cutoff x omega) exceeds a box side";
  }
  out.tables.push_back(ref_map);
  const Profile layer_profile =
      timed("references", [&] { return model_profile(*points, bin, rmax, refs.layer, depth); });
  Profile layer_scaled = layer_profile;
  for (double& v : layer_scaled.value) v *= s.force;
  out.tables.push_back(profile_table("profile_base_force_layer", layer_scaled));
  // Over the box only: the part of F that reaches the base inside the walls.
  (*j.references)["layer"] =
      timed("profiles", [&] { return map_integral(sample_radial(*points, [&](double r) { return tl(r); })); });
  const Profile bous_cg_unit =
      bous_cg ? timed("profiles", [&] { return circular_profile(*bous_cg, bin, rmax); }) : Profile{};
  const Profile layer_cg_unit =
      layer_cg ? timed("profiles", [&] { return circular_profile(*layer_cg, bin, rmax); }) : Profile{};
  Profile layer_cg_scaled = layer_cg_unit;
  for (double& v : layer_cg_scaled.value) v *= s.force;

  std::map<std::string, BaseForceSourceMetrics>& sources = j.sources.emplace();
  // A smoothed map on the DEM's points, against the smoothed references.
  auto like_with_like = [&](const ScalarMap& m, Profile* p_out) {
    const Profile p = timed("profiles", [&] { return circular_profile(m, bin, rmax); });
    if (p_out) *p_out = p;
    BaseForceProfileMetrics r;
    r.profile = analyse_profiles(p, bous_cg_unit, "boussinesq_cg", depth, s, &m);
    r.integral = timed("profiles", [&] { return map_integral(m); });
    r.integral_over_applied = r.integral / s.force;
    r.layer_fit = timed("fits", [&] { return fit_force(p, layer_cg_unit); }).force;
    r.layer_profile_misfit = profile_misfit(p, layer_cg_scaled);
    r.misfit = {{"boussinesq_cg", timed("fits", [&] { return misfit(m.value, bous_cg_scaled); })},
                {"layer_cg", timed("fits", [&] { return misfit(m.value, layer_cg_map_scaled); })}};
    return r;
  };
  // A map against the unsmoothed references (the FEM's own like pair;
  // for the DEM, not like with like).
  auto point_pair = [&](const ScalarMap& m, Profile* p_out) {
    Profile p;
    BaseForceProfileMetrics r;
    r.profile = analyse(m, refs.point, "boussinesq", depth, s, &p);
    if (p_out) *p_out = p;
    r.integral = timed("profiles", [&] { return map_integral(m); });
    r.integral_over_applied = r.integral / s.force;
    const Profile own_layer = &m == points
                                  ? layer_profile
                                  : timed("references", [&] { return model_profile(m, bin, rmax, refs.layer, depth); });
    r.layer_fit = timed("fits", [&] { return fit_force(p, own_layer); }).force;
    r.layer_profile_misfit = profile_misfit(p, layer_scaled);
    return r;
  };
  Profile dem_p;
  if (b.dem) {
    BaseForceSourceMetrics d;
    if (can_smooth) {
      d.own = like_with_like(*b.dem, &dem_p);
      Profile unused;
      d.point_references = point_pair(*b.dem, &unused);
      d.point_references->like_with_like = false;
    } else {
      d.own = point_pair(*b.dem, &dem_p);
    }
    sources["dem"] = d;
    out.tables.push_back(profile_table("profile_base_force_dem", dem_p));
    directional_tables("profile_base_force_dem", *b.dem, s, out.tables);
  }
  OutputTable fem_smoothed_maps{"base_force_fem_smoothed", {"x", "y"}, {points->x, points->y}};
  for (const auto& [name, m] : b.fem) {
    Profile p;
    BaseForceSourceMetrics f;
    f.own = point_pair(m, &p);
    out.tables.push_back(profile_table("profile_base_force_" + name, p));
    if (b.dem) {
      // The raw nodal traction beside the DEM's smoothed map: not like with like.
      f.own.dem_profile_misfit = profile_misfit(dem_p, p);
      f.own.dem_profile_misfit_like_with_like = false;
    }
    const auto r = b.fem_reactions.find(name);
    if (can_smooth && r != b.fem_reactions.end()) {
      const ScalarMap sm = timed("kernel_averaging", [&] { return smooth_point_forces(*points, r->second, kernel); });
      Profile ps;
      BaseForceProfileMetrics g = like_with_like(sm, &ps);
      double reactions = 0;
      for (double v : r->second.f) reactions += v;
      g.reaction_sum_over_applied = reactions / s.force;
      g.dem_misfit = timed("fits", [&] { return misfit(*b.dem, sm); });
      g.dem_profile_misfit = profile_misfit(dem_p, ps);
      g.dem_to_fem_ratio = timed("fits", [&] { return fit_force(dem_p, ps); }).force;
      f.smoothed = g;
      out.tables.push_back(profile_table("profile_base_force_" + name + "_smoothed", ps));
      directional_tables("profile_base_force_" + name + "_smoothed", sm, s, out.tables);
      fem_smoothed_maps.columns.push_back(name);
      fem_smoothed_maps.data.push_back(sm.value);
    }
    sources[name] = f;
  }
  if (fem_smoothed_maps.columns.size() > 2) out.tables.push_back(fem_smoothed_maps);
  return j;
}

std::map<std::string, SideWallMetrics> analyse_sides(const ComparisonInput& in, ComparisonResult& out) {
  const ComparisonSettings& s = in.settings;
  std::map<std::string, SideWallMetrics> j;
  const HalfSpace h{s.force, s.nu, 1.0};
  // The coarse-grained (sigma_xx + sigma_yy)/2 on the walls, tabulated once
  // in (r, depth) over the range the walls span (like with like for the DEM).
  std::optional<RadialDepthTable> cg_table;
  if (!in.sides.empty()) {
    double r_lo = 1e300, r_hi = 0, z_lo = 1e300, z_hi = -1e300;
    for (const SideMaps& side : in.sides)
      for (std::size_t i = 0; i < side.z.size(); ++i) {
        const double r = std::hypot(side.px[i], side.py[i]), zeta = s.z_load - side.z[i];
        r_lo = std::min(r_lo, r), r_hi = std::max(r_hi, r), z_lo = std::min(z_lo, zeta), z_hi = std::max(z_hi, zeta);
      }
    const SmoothedBoussinesq sb{s.force, s.nu, s.omega, s.z_load};
    const PartClock::Scope scope(active_clock, "references");
    cg_table.emplace([&](double r, double zeta) { return 0.5 * smoothed_inplane_trace(sb, r, zeta); }, r_lo,
                     r_hi, z_lo, z_hi, 0.1);
  }
  for (const SideMaps& side : in.sides) {
    std::vector<double> ref(side.z.size()), ref_cg(side.z.size());
    std::optional<PartClock::Scope> references_clock(std::in_place, active_clock, "references");
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const Stress st = boussinesq_stress(h, side.px[i], side.py[i], s.z_load - side.z[i]);
      ref[i] = 0.5 * (st.xx + st.yy);
      ref_cg[i] = (*cg_table)(std::hypot(side.px[i], side.py[i]), s.z_load - side.z[i]);
    }
    references_clock.reset();
    out.tables.push_back(
        {"reference_" + side.name, {"a", "z", "boussinesq", "boussinesq_cg"}, {side.a, side.z, ref, ref_cg}});
    SideWallMetrics& js = j[side.name];
    // The wall's inward normal and area (its side times the load height, the
    // FEM box's height): the unsmoothed wall loads as a mean normal stress.
    const bool x_wall = side.name == "side_xlo" || side.name == "side_xhi";
    const int axis = x_wall ? 0 : 1;
    const double inward = (side.name == "side_xlo" || side.name == "side_ylo") ? 1.0 : -1.0;
    const double area = (x_wall ? s.ly : s.lx) * s.z_load;
    auto wall_load = [&](const Vec3& on_solid) {
      return WallLoad{inward * on_solid[static_cast<std::size_t>(axis)] / area, on_solid[2] / s.force};
    };
    if (side.dem) {
      WallSourceMetrics& d = js["dem"];
      d.mean = std::accumulate(side.dem->begin(), side.dem->end(), 0.0) / side.dem->size();
      d.misfit_boussinesq_cg = timed("fits", [&] { return misfit(*side.dem, ref_cg); });
      d.misfit_boussinesq = timed("fits", [&] { return misfit(*side.dem, ref); });
      d.mean_normal_stress = side.dem_normal_mean;
      if (side.dem_wall_force) {
        // summary.json gives the force of the packing on the wall: the wall's on the packing is minus it.
        const auto& f = *side.dem_wall_force;
        d.wall_contact_load = wall_load({-f[0], -f[1], -f[2]});
      }
    }
    for (const auto& [name, v] : side.fem) {
      WallSourceMetrics& f = js[name];
      f.mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
      f.misfit_boussinesq = timed("fits", [&] { return misfit(v, ref); });
      if (side.dem && side.dem->size() == v.size()) f.dem_misfit = timed("fits", [&] { return misfit(*side.dem, v); });
      if (const auto n = side.fem_normal_mean.find(name); n != side.fem_normal_mean.end())
        f.mean_normal_stress = n->second;
      if (const auto r = side.fem_reaction.find(name); r != side.fem_reaction.end())
        f.support_reaction_load = wall_load(r->second);
      // Like with like: the FEM wall map averaged with the DEM's kernel (cut at the wall and the base).
      const auto sm = side.fem_smoothed.find(name);
      if (sm != side.fem_smoothed.end()) {
        const std::vector<double>& u = sm->second;
        SmoothedWallMetrics& w = f.smoothed_3d.emplace();
        w.mean = std::accumulate(u.begin(), u.end(), 0.0) / u.size();
        if (const auto n = side.fem_smoothed_normal_mean.find(name); n != side.fem_smoothed_normal_mean.end())
          w.mean_normal_stress = n->second;
        if (side.dem && side.dem->size() == u.size())
          w.dem_misfit = timed("fits", [&] { return misfit(*side.dem, u); });
      }
    }
  }
  return j;
}

DisplacementMetrics analyse_displacement(const ComparisonInput& in, ComparisonResult& out) {
  const ComparisonSettings& s = in.settings;
  DisplacementMetrics j;
  const double exclude = 1.0;  // d: the load is spread over a particle
  std::optional<ElasticFit> for_arrows;
  const DisplacementSamples* arrow_points = nullptr;
  for (const auto& [name, u] : in.slice_displacement) {
    try {
      // Primary fit with a rigid vertical offset: the box's base is fixed while
      // the half-space still moves at that depth; a translation absorbs the
      // difference (on the FEM box it recovers the FEM's own nu, see notes).
      const ElasticFit f = timed("fits", [&] { return fit_poisson_and_shear(u, s.force, s.z_load, exclude, true); });
      const ElasticFit fn = timed("fits", [&] { return fit_poisson_and_shear(u, s.force, s.z_load, exclude, false); });
      j.sources[name] = SliceFitMetrics{std::nullopt, f, exclude, fn};
      if (name == "dem" || !for_arrows) {
        for_arrows = f;
        arrow_points = &u;
        if (name == "dem") out.fitted_nu = f.nu;
        else if (!out.fitted_nu) out.fitted_nu = f.nu;
      }
    } catch (const std::runtime_error& e) {
      j.sources[name].error = e.what();
    }
  }
  if (for_arrows && arrow_points) {
    const HalfSpace h{s.force, for_arrows->nu, for_arrows->shear_modulus};
    const DisplacementSamples& p = *arrow_points;
    std::vector<double> ux(p.size()), uy(p.size()), uz(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double zeta = s.z_load - p.z[i];
      const double rho = std::sqrt(p.x[i] * p.x[i] + p.y[i] * p.y[i] + zeta * zeta);
      if (rho < 0.5 || zeta < 0) continue;  // singular at the load point
      const Displacement d = boussinesq_displacement(h, p.x[i], p.y[i], zeta);
      ux[i] = d.x, uy[i] = d.y, uz[i] = d.z + for_arrows->offset_z;
    }
    out.tables.push_back({"slice_y0_boussinesq_displacement", {"x", "y", "z", "u_x", "u_y", "u_z"},
                          {p.x, p.y, p.z, ux, uy, uz}});
    j.boussinesq_arrows_from = ArrowsFrom{for_arrows->nu, for_arrows->shear_modulus};
  }
  return j;
}
}  // namespace

ComparisonResult run_comparison(const ComparisonInput& in, PartClock* clock) {
  active_clock = clock;
  struct Reset {
    ~Reset() { active_clock = nullptr; }
  } reset;
  ComparisonResult out;
  const ComparisonSettings& s = in.settings;
  ComparisonMetrics& m = out.metrics;
  m.settings = {s.force, s.z_load, s.lx, s.ly, s.nu, s.omega, s.config.profile_bin, inscribed_radius(s),
                s.config.fit_depth == FitDepth::geometry ? "geometry" : "free",
                s.base == BaseCondition::bonded ? "bonded" : "smooth",
                s.config.four_fold_threshold,
                "amplitude A4 = sqrt(a4^2 + b4^2)/a0 of the least-squares fit of sum_{m<=4} (a_m cos m theta + "
                    "b_m sin m theta), each with a linear term in r - R, over the annulus |r - R| <= w: R the circular "
                    "profile's maximum where off the axis, else where it falls to half (docs/comparison.md); "
                    "shape four-fold where the maximum is off the axis and A4 >= four_fold_threshold",
                "compression positive; depth = z_load - z; F_B fitted to the like reference "
                "(coarse-grained Boussinesq for the DEM, point Boussinesq for the FEM) "
                "profiled on the same points"};
  m.plane = analyse_plane(in, out);
  m.base_force = analyse_base_force(in, out);
  m.side_walls = analyse_sides(in, out);
  m.displacement = analyse_displacement(in, out);
  return out;
}

}  // namespace cvd::compare
