// The keys of DIR/compare/metrics.json (docs/comparison.md "metrics.json"):
// each record's field list is written once, as a function over a visitor,
// and run by a Writer (to_json) and a Reader (from_json). The visitor's verb
// says how a key is kept:
//   req      always written;
//   nul      always written, null where the optional is empty;
//   opt      written only where the optional holds a value;
//   opt_nul  written only where the outer optional holds a value, null
//            there when the inner one is empty.
// A number that is not finite is written as null (nlohmann's dump) and read
// back as NaN.
#include "compare/metrics.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "compare/run_dir_io.hpp"

namespace cvd::compare {
using nlohmann::json;

namespace {

// A key that is missing or of the wrong type, with the path down to it.
class KeyError : public std::runtime_error {
 public:
  KeyError(std::string path, const std::string& reason)
      : std::runtime_error(reason), path_(std::move(path)) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

class Writer {
 public:
  explicit Writer(json& j) : j_(j) { j_ = json::object(); }
  template <class T>
  void req(const char* key, const T& v) {
    j_[key] = v;
  }
  template <class T>
  void nul(const char* key, const std::optional<T>& v) {
    j_[key] = v ? json(*v) : json(nullptr);
  }
  template <class T>
  void opt(const char* key, const std::optional<T>& v) {
    if (v) j_[key] = *v;
  }
  template <class T>
  void opt_nul(const char* key, const std::optional<std::optional<T>>& v) {
    if (v) nul(key, *v);
  }
  json& object() { return j_; }

 private:
  json& j_;
};

class Reader {
 public:
  explicit Reader(const json& j) : j_(j) {
    if (!j_.is_object()) throw KeyError("", std::string("expected an object, found ") + j_.type_name());
  }
  template <class T>
  void req(const char* key, T& v) {
    const auto it = j_.find(key);
    if (it == j_.end()) throw KeyError(key, "missing");
    guarded(key, [&] { read(*it, v); });
  }
  template <class T>
  void nul(const char* key, std::optional<T>& v) {
    const auto it = j_.find(key);
    if (it == j_.end() || it->is_null()) return v.reset();
    guarded(key, [&] { read(*it, v.emplace()); });
  }
  template <class T>
  void opt(const char* key, std::optional<T>& v) {
    nul(key, v);
  }
  template <class T>
  void opt_nul(const char* key, std::optional<std::optional<T>>& v) {
    const auto it = j_.find(key);
    if (it == j_.end()) return v.reset();
    if (it->is_null()) return void(v.emplace());
    guarded(key, [&] { read(*it, v.emplace().emplace()); });
  }
  const json& object() const { return j_; }

  static void read(const json& j, double& v) {
    v = j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
  }
  template <class T>
  static void read(const json& j, std::map<std::string, T>& m) {
    if (!j.is_object()) throw KeyError("", std::string("expected an object, found ") + j.type_name());
    m.clear();
    for (auto it = j.begin(); it != j.end(); ++it) guarded(it.key(), [&] { read(it.value(), m[it.key()]); });
  }
  template <class T>
  static void read(const json& j, T& v) {
    j.get_to(v);
  }

 private:
  // Runs f, naming `key` in front of the path of any error it raises.
  template <class F>
  static void guarded(const std::string& key, F&& f) {
    try {
      f();
    } catch (const KeyError& e) {
      throw KeyError(e.path().empty() ? key : key + "." + e.path(), e.what());
    } catch (const json::exception& e) {
      throw KeyError(key, e.what());
    }
  }
  const json& j_;
};

// ---- field lists ----

template <class V, class S>
void misfit_fields(V& v, S& m) {
  v.req("relative_l2", m.relative_l2);
  v.req("relative_max", m.relative_max);
}

template <class V, class S>
void settings_fields(V& v, S& s) {
  v.req("force", s.force);
  v.req("z_load", s.z_load);
  v.req("lx", s.lx);
  v.req("ly", s.ly);
  v.req("nu", s.nu);
  v.req("omega", s.omega);
  v.req("profile_bin", s.profile_bin);
  v.req("profile_range", s.profile_range);
  v.req("fit_depth", s.fit_depth);
  v.req("layer_base", s.layer_base);
  v.req("four_fold_threshold", s.four_fold_threshold);
  v.req("anisotropy_definition", s.anisotropy_definition);
  v.req("convention", s.convention);
}

template <class V, class S>
void width_at_fraction_fields(V& v, S& w) {
  v.req("fraction", w.fraction);
  v.nul("width", w.width);
  v.nul("width_reference", w.width_reference);
  v.nul("width_ratio", w.width_ratio);
}

template <class V, class S>
void free_depth_fit_fields(V& v, S& f) {
  v.req("depth", f.depth);
  v.req("fitted_force", f.fitted_force);
  v.req("fitted_force_over_applied", f.fitted_force_over_applied);
  v.req("relative_residual", f.relative_residual);
}

template <class V, class S>
void profile_fields(V& v, S& p) {
  v.req("reference", p.reference);
  v.req("shape", p.shape);
  v.nul("fwhm", p.fwhm);
  v.nul("fwhm_reference", p.fwhm_reference);
  v.nul("width_ratio", p.width_ratio);
  v.req("fwhm_boussinesq_formula", p.fwhm_boussinesq_formula);
  v.nul("width_ratio_formula", p.width_ratio_formula);
  v.req("fitted_force", p.fitted_force);
  v.req("fitted_force_over_applied", p.fitted_force_over_applied);
  v.req("fit_relative_residual", p.fit_relative_residual);
  v.req("fit_depth", p.fit_depth);
  v.opt("anisotropy", p.anisotropy);
  v.opt("width_ratio_null_because", p.width_ratio_null_because);
  v.opt("width_at_fraction", p.width_at_fraction);
  v.opt("free_depth_fit", p.free_depth_fit);
}

template <class V, class S>
void reference_shape_fields(V& v, S& r) {
  v.nul("fwhm", r.fwhm);
  v.req("shape", r.shape);
}

template <class V, class S>
void smoothed_plane_fields(V& v, S& m) {
  v.nul("fwhm", m.fwhm);
  v.req("shape", m.shape);
  v.req("anisotropy", m.anisotropy);
  v.nul("dem_misfit", m.dem_misfit);
  v.req("dem_to_fem_ratio", m.dem_to_fem_ratio);
}

template <class V, class S>
void plane_source_fields(V& v, S& s) {
  profile_fields(v, s.profile);
  v.opt("misfit", s.misfit);
  v.opt("point_reference_fit", s.point_reference_fit);
  v.opt("smoothed_3d", s.smoothed_3d);
  v.opt("smoothed_in_plane", s.smoothed_in_plane);
  v.opt("smoothing", s.smoothing);
  v.opt_nul("dem_profile_misfit", s.dem_profile_misfit);
}

template <class V, class S>
void plane_fields(V& v, S& p) {
  v.req("plane", p.plane);
  v.req("z", p.z);
  v.req("depth", p.depth);
  v.req("fwhm_boussinesq_formula", p.fwhm_boussinesq_formula);
  v.opt("references", p.references);
  v.opt("sources", p.sources);
}

template <class V, class S>
void base_force_profile_fields(V& v, S& b) {
  profile_fields(v, b.profile);
  v.req("integral", b.integral);
  v.req("integral_over_applied", b.integral_over_applied);
  v.req("layer_fit", b.layer_fit);
  v.nul("layer_profile_misfit", b.layer_profile_misfit);
  v.opt("misfit", b.misfit);
  v.opt("like_with_like", b.like_with_like);
  v.opt_nul("dem_profile_misfit", b.dem_profile_misfit);
  v.opt("dem_profile_misfit_like_with_like", b.dem_profile_misfit_like_with_like);
  v.opt("reaction_sum_over_applied", b.reaction_sum_over_applied);
  v.opt("dem_misfit", b.dem_misfit);
  v.opt("dem_to_fem_ratio", b.dem_to_fem_ratio);
}

template <class V, class S>
void base_force_source_fields(V& v, S& b) {
  base_force_profile_fields(v, b.own);
  v.opt("point_references", b.point_references);
  v.opt("smoothed", b.smoothed);
}

// base_force.references: reference -> {"integral_over_applied": x}.
struct ReferenceIntegral {
  double integral_over_applied = 0;
};
void to_json(json& j, const ReferenceIntegral& r) { Writer(j).req("integral_over_applied", r.integral_over_applied); }
void from_json(const json& j, ReferenceIntegral& r) { Reader(j).req("integral_over_applied", r.integral_over_applied); }

template <class V, class S>
void base_force_fields(V& v, S& b) {
  v.req("depth", b.depth);
  std::optional<std::map<std::string, ReferenceIntegral>> refs;
  if constexpr (std::is_same_v<V, Writer>) {
    if (b.references) {
      refs.emplace();
      for (const auto& [name, x] : *b.references) (*refs)[name].integral_over_applied = x;
    }
    v.opt("references", refs);
  } else {
    v.opt("references", refs);
    b.references.reset();
    if (refs) {
      b.references.emplace();
      for (const auto& [name, r] : *refs) (*b.references)[name] = r.integral_over_applied;
    }
  }
  v.opt("smoothing", b.smoothing);
  v.opt("smoothing_skipped_because", b.smoothing_skipped_because);
  v.opt("sources", b.sources);
}

template <class V, class S>
void wall_load_fields(V& v, S& w) {
  v.req("normal_per_area", w.normal_per_area);
  v.req("vertical_over_applied", w.vertical_over_applied);
}

template <class V, class S>
void smoothed_wall_fields(V& v, S& w) {
  v.req("mean", w.mean);
  v.opt("mean_normal_stress", w.mean_normal_stress);
  v.opt("dem_misfit", w.dem_misfit);
}

template <class V, class S>
void wall_source_fields(V& v, S& w) {
  v.req("mean", w.mean);
  v.opt("misfit_boussinesq_cg", w.misfit_boussinesq_cg);
  v.req("misfit_boussinesq", w.misfit_boussinesq);
  v.opt("dem_misfit", w.dem_misfit);
  v.opt("mean_normal_stress", w.mean_normal_stress);
  v.opt("wall_contact_load", w.wall_contact_load);
  v.opt("support_reaction_load", w.support_reaction_load);
  v.opt("smoothed_3d", w.smoothed_3d);
}

template <class V, class S>
void arrows_fields(V& v, S& a) {
  v.req("nu", a.nu);
  v.req("shear_modulus", a.shear_modulus);
}

template <class V, class S>
void comparison_fields(V& v, S& m) {
  v.req("settings", m.settings);
  v.req("plane", m.plane);
  v.req("base_force", m.base_force);
  v.req("side_walls", m.side_walls);
  v.req("displacement", m.displacement);
}

template <class V, class S>
void box_fields(V& v, S& b) {
  v.req("nx", b.nx);
  v.req("ny", b.ny);
  v.req("layers", b.layers);
  v.req("lx", b.lx);
  v.req("ly", b.ly);
}

template <class V, class S>
void scene_fields(V& v, S& s) {
  v.req("name", s.name);
  v.req("source", s.source);
  v.req("particles", s.particles);
  v.req("box", s.box);
  v.req("top_centre_height", s.top_centre_height);
  v.req("load_force", s.load_force);
  v.req("load_particles", s.load_particles);
  v.req("mu", s.mu);
  v.req("mu_base", s.mu_base);
  v.req("kn", s.kn);
  v.req("kt", s.kt);
  v.req("t_c_pair", s.t_c_pair);
  v.req("restitution_pair", s.restitution_pair);
  v.req("dt", s.dt);
  v.req("fem_nu", s.fem_nu);
  v.req("cg_omega", s.cg_omega);
  v.opt("fitted_nu", s.fitted_nu);
}

template <class V, class S>
void fem_constants_fields(V& v, S& c) {
  v.req("material", c.material);
  v.req("C11", c.C11);
  v.req("C12", c.C12);
  v.req("C44", c.C44);
  v.opt("lattice", c.lattice);
}

template <class V, class S>
void fem_fitted_fields(V& v, S& f) {
  v.req("fitted_nu", f.fitted_nu);
  v.req("run", f.run);
  v.opt("skipped_because", f.skipped_because);
}

template <class V, class S>
void run_record_fields(V& v, S& r) {
  v.req("scene", r.scene);
  v.req("timings_seconds", r.timings_seconds);
  v.req("versions", r.versions);
  v.req("fem_labels", r.fem_labels);
  v.req("fem_constants", r.fem_constants);
  v.opt("fitted_in_box", r.fitted_in_box);
  v.opt("fem_fitted", r.fem_fitted);
  v.opt("scene_hash", r.scene_hash);
}

template <class V, class S>
void table_file_fields(V& v, S& t) {
  v.req("path", t.path);
  v.req("columns", t.columns);
}

template <class V, class S>
void continuum_misfit_fields(V& v, S& c) {
  v.req("continuum", c.continuum);
  v.req("misfit", c.misfit);
}

// The class is written by Verdict's own to_json / from_json (a name).
template <class V, class S>
void verdict_fields(V& v, S& d) {
  v.req("text", d.text);
  v.req("within", d.within);
  v.req("fails", d.fails);
  v.req("measure", d.measure);
  v.req("misfits", d.misfits);
  v.nul("best_isotropic", d.best_isotropic);
  v.nul("best_anisotropic", d.best_anisotropic);
  v.nul("best", d.best);
}

template <class V, class S>
void metrics_file_fields(V& v, S& m) {
  comparison_fields(v, m.comparison);
  run_record_fields(v, m.run);
  v.req("files", m.files);
  v.opt("verdict", m.verdict);
}

}  // namespace

// The records whose JSON is exactly their field list.
#define CVD_METRICS_JSON(Type, list)                                     \
  void to_json(json& j, const Type& s) {                                 \
    Writer w(j);                                                         \
    list(w, s);                                                          \
  }                                                                      \
  void from_json(const json& j, Type& s) {                               \
    Reader r(j);                                                         \
    list(r, s);                                                          \
  }

CVD_METRICS_JSON(Misfit, misfit_fields)
CVD_METRICS_JSON(MetricsSettings, settings_fields)
CVD_METRICS_JSON(WidthAtFraction, width_at_fraction_fields)
CVD_METRICS_JSON(FreeDepthFit, free_depth_fit_fields)
CVD_METRICS_JSON(ProfileMetrics, profile_fields)
CVD_METRICS_JSON(ReferenceShape, reference_shape_fields)
CVD_METRICS_JSON(SmoothedPlaneMetrics, smoothed_plane_fields)
CVD_METRICS_JSON(PlaneSourceMetrics, plane_source_fields)
CVD_METRICS_JSON(PlaneMetrics, plane_fields)
CVD_METRICS_JSON(BaseForceProfileMetrics, base_force_profile_fields)
CVD_METRICS_JSON(BaseForceSourceMetrics, base_force_source_fields)
CVD_METRICS_JSON(BaseForceMetrics, base_force_fields)
CVD_METRICS_JSON(WallLoad, wall_load_fields)
CVD_METRICS_JSON(SmoothedWallMetrics, smoothed_wall_fields)
CVD_METRICS_JSON(WallSourceMetrics, wall_source_fields)
CVD_METRICS_JSON(ArrowsFrom, arrows_fields)
CVD_METRICS_JSON(ComparisonMetrics, comparison_fields)
CVD_METRICS_JSON(SceneRecord::Box, box_fields)
CVD_METRICS_JSON(SceneRecord, scene_fields)
CVD_METRICS_JSON(FemConstants, fem_constants_fields)
CVD_METRICS_JSON(FemFittedRecord, fem_fitted_fields)
CVD_METRICS_JSON(RunRecord, run_record_fields)
CVD_METRICS_JSON(TableFile, table_file_fields)
CVD_METRICS_JSON(ContinuumMisfit, continuum_misfit_fields)
CVD_METRICS_JSON(MetricsFile, metrics_file_fields)
#undef CVD_METRICS_JSON

// ---- records with a derived or mixed layout ----

// "class" is the verdict class's name (compare/verdict.hpp to_string).
void to_json(json& j, const Verdict& d) {
  Writer w(j);
  verdict_fields(w, d);
  j["class"] = to_string(d.verdict_class);
}
void from_json(const json& j, Verdict& d) {
  Reader r(j);
  std::string name;
  r.req("class", name);
  bool known = false;
  for (VerdictClass c : {VerdictClass::isotropic, VerdictClass::anisotropic, VerdictClass::approximate,
                         VerdictClass::none})
    if (to_string(c) == name) d.verdict_class = c, known = true;
  if (!known) throw KeyError("class", "unknown verdict class '" + name + "'");
  verdict_fields(r, d);
}

// "class" is the shape class's name (compare/profile.hpp to_string).
void to_json(json& j, const Shape& s) {
  j = {{"class", to_string(s.shape)}, {"axis", s.axis}, {"peak", s.peak}, {"peak_radius", s.peak_radius},
       {"dip", s.dip}};
}
void from_json(const json& j, Shape& s) {
  Reader r(j);
  std::string name;
  r.req("class", name);
  bool known = false;
  for (ShapeClass c : {ShapeClass::one_peak, ShapeClass::two_peak, ShapeClass::four_fold})
    if (to_string(c) == name) s.shape = c, known = true;
  if (!known) throw KeyError("class", "unknown shape class '" + name + "'");
  r.req("axis", s.axis);
  r.req("peak", s.peak);
  r.req("peak_radius", s.peak_radius);
  r.req("dip", s.dip);
}

// The four-fold numbers; maxima_along and undefined_because follow from them.
void to_json(json& j, const AnisotropyMetrics& a) {
  j = {{"circle_radius", a.circle.radius}, {"circle_chosen_as", a.circle.chosen_as}};
  if (!a.four_fold) {
    j["amplitude"] = nullptr;
    j["undefined_because"] = "too few map points near the circle";
    return;
  }
  const FourFold& f = *a.four_fold;
  j["amplitude"] = f.amplitude;
  j["signed_cos4"] = f.signed_a4;
  j["sin4"] = f.b4;
  j["two_fold"] = f.a2;
  j["mean_on_circle"] = f.mean;
  j["annulus_half_width"] = f.half_width;
  j["points"] = f.points;
  j["maxima_along"] = !std::isfinite(f.signed_a4) ? "undefined"
                      : std::abs(f.signed_a4) < 1e-3 ? "none"
                      : f.signed_a4 > 0              ? "axes"
                                                     : "diagonals";
  if (!std::isfinite(f.amplitude)) j["undefined_because"] = "the mean on the circle is not positive";
}
void from_json(const json& j, AnisotropyMetrics& a) {
  Reader r(j);
  r.req("circle_radius", a.circle.radius);
  r.req("circle_chosen_as", a.circle.chosen_as);
  a.four_fold.reset();
  if (!j.contains("signed_cos4")) return;
  FourFold& f = a.four_fold.emplace();
  f.radius = a.circle.radius;
  r.req("amplitude", f.amplitude);
  r.req("signed_cos4", f.signed_a4);
  r.req("sin4", f.b4);
  r.req("two_fold", f.a2);
  r.req("mean_on_circle", f.mean);
  r.req("annulus_half_width", f.half_width);
  r.req("points", f.points);
}

// A failed fit writes only its error.
void to_json(json& j, const SliceFitMetrics& s) {
  if (s.error) {
    j = {{"error", *s.error}};
    return;
  }
  j = {{"nu", s.fit.nu}, {"shear_modulus", s.fit.shear_modulus}, {"offset_z", s.fit.offset_z},
       {"relative_residual", s.fit.relative_residual}, {"points", s.fit.points}, {"exclude_radius", s.exclude_radius},
       {"without_offset", {{"nu", s.without_offset.nu}, {"shear_modulus", s.without_offset.shear_modulus},
                           {"relative_residual", s.without_offset.relative_residual}}}};
}
void from_json(const json& j, SliceFitMetrics& s) {
  Reader r(j);
  r.opt("error", s.error);
  if (s.error) return;
  r.req("nu", s.fit.nu);
  r.req("shear_modulus", s.fit.shear_modulus);
  r.req("offset_z", s.fit.offset_z);
  r.req("relative_residual", s.fit.relative_residual);
  r.req("points", s.fit.points);
  r.req("exclude_radius", s.exclude_radius);
  const auto it = j.find("without_offset");
  if (it == j.end()) throw KeyError("without_offset", "missing");
  Reader w(*it);
  try {
    w.req("nu", s.without_offset.nu);
    w.req("shear_modulus", s.without_offset.shear_modulus);
    w.req("relative_residual", s.without_offset.relative_residual);
  } catch (const KeyError& e) {
    throw KeyError("without_offset." + e.path(), e.what());
  }
}

// "displacement": one key per source beside boussinesq_arrows_from.
void to_json(json& j, const DisplacementMetrics& d) {
  j = json::object();
  for (const auto& [name, fit] : d.sources) j[name] = fit;
  if (d.boussinesq_arrows_from) j["boussinesq_arrows_from"] = *d.boussinesq_arrows_from;
}
void from_json(const json& j, DisplacementMetrics& d) {
  Reader r(j);
  r.opt("boussinesq_arrows_from", d.boussinesq_arrows_from);
  d.sources.clear();
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "boussinesq_arrows_from") {
      std::optional<SliceFitMetrics> one;
      r.opt(it.key().c_str(), one);
      if (one) d.sources[it.key()] = *one;
    }
}

// "timings_seconds": stage -> seconds, and the comparison's parts under "compare_parts".
void to_json(json& j, const Timings& t) {
  j = json::object();
  for (const auto& [stage, s] : t.stages) j[stage] = s;
  if (t.compare_parts) j["compare_parts"] = *t.compare_parts;
}
void from_json(const json& j, Timings& t) {
  Reader r(j);
  r.opt("compare_parts", t.compare_parts);
  t.stages.clear();
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "compare_parts") r.req(it.key().c_str(), t.stages[it.key()]);
}

MetricsFile read_metrics(const std::string& path) {
  const json j = read_json(path);
  try {
    return j.get<MetricsFile>();
  } catch (const KeyError& e) {
    throw InputFileError(path + ": key '" + e.path() + "': " + e.what());
  }
}

}  // namespace cvd::compare
