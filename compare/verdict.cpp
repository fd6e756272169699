#include "compare/verdict.hpp"

#include <fmt/format.h>

#include <cmath>

#include "compare/metrics.hpp"

namespace cvd::compare {

std::string to_string(VerdictClass c) {
  switch (c) {
    case VerdictClass::isotropic: return "isotropic";
    case VerdictClass::anisotropic: return "anisotropic";
    case VerdictClass::approximate: return "approximate";
    case VerdictClass::none: return "none";
  }
  return "?";
}

std::string continuum_label(const std::string& continuum) {
  static const std::map<std::string, std::string> labels = {
      {"boussinesq", "Boussinesq half-space"},
      {"layer", "bonded elastic layer"},
      {"fem", "FEM (the scene's solid)"},
      {"fem_lattice", "FEM cubic (lattice constants)"},
      {"fem_fitted", "FEM isotropic (half-space fitted nu)"},
      {"fitted_isotropic", "FEM isotropic fitted in the box"},
      {"fitted_cubic", "FEM cubic fitted in the box"}};
  const auto it = labels.find(continuum);
  return it == labels.end() ? continuum : it->second;
}

// The scene's own FEM solid is isotropic unless the scene asked for a cubic
// or the lattice's material (metrics.json fem_labels).
bool continuum_is_isotropic(const std::string& continuum, const RunRecord& run) {
  if (continuum == "fem") {
    const auto it = run.fem_labels.find("fem");
    return it == run.fem_labels.end() || it->second == "isotropic";
  }
  return continuum != "fem_lattice" && continuum != "fitted_cubic";
}

namespace {

// cvd fit's base-map misfit of the best solid of one kind (fit/summary.json,
// "isotropic" or "cubic" . "base_misfit"): the same map and kernel, its norm
// the DEM's (docs/comparison.md "Fitted constants").
std::optional<double> fitted_base_misfit(const RunRecord& run, const char* kind) {
  if (!run.fitted_in_box || !run.fitted_in_box->is_object()) return std::nullopt;
  const auto solid = run.fitted_in_box->find(kind);
  if (solid == run.fitted_in_box->end() || !solid->is_object()) return std::nullopt;
  const auto m = solid->find("base_misfit");
  if (m == solid->end() || !m->is_number()) return std::nullopt;
  return m->get<double>();
}

std::optional<ContinuumMisfit> best_of(const std::map<std::string, double>& misfits, const RunRecord& run,
                                       std::optional<bool> isotropic) {
  std::optional<ContinuumMisfit> best;
  for (const auto& [name, m] : misfits) {
    if (isotropic && continuum_is_isotropic(name, run) != *isotropic) continue;
    if (!best || m < best->misfit) best = ContinuumMisfit{name, m};
  }
  return best;
}

std::string percent(double m) { return fmt::format("{:.3g}%", 100 * m); }

}  // namespace

// The base-force map's like-with-like misfits (compare/comparison.cpp):
// analytic references smoothed with the DEM kernel, FEM nodal reactions
// smoothed with it, and the solids cvd fit found.
std::map<std::string, double> continuum_misfits(const ComparisonMetrics& m, const RunRecord& run) {
  std::map<std::string, double> out;
  auto keep = [&](const std::string& name, std::optional<double> v) {
    if (v && std::isfinite(*v)) out[name] = *v;
  };
  if (m.base_force.sources) {
    const auto& sources = *m.base_force.sources;
    if (const auto dem = sources.find("dem"); dem != sources.end() && dem->second.own.misfit) {
      const auto& refs = *dem->second.own.misfit;
      for (const auto& [name, ref] : {std::pair{"boussinesq", "boussinesq_cg"}, std::pair{"layer", "layer_cg"}})
        if (const auto it = refs.find(ref); it != refs.end()) keep(name, it->second.relative_l2);
    }
    for (const char* variant : {"fem", "fem_lattice", "fem_fitted"})
      if (const auto it = sources.find(variant);
          it != sources.end() && it->second.smoothed && it->second.smoothed->dem_misfit)
        keep(variant, it->second.smoothed->dem_misfit->relative_l2);
  }
  keep("fitted_isotropic", fitted_base_misfit(run, "isotropic"));
  keep("fitted_cubic", fitted_base_misfit(run, "cubic"));
  return out;
}

std::optional<Verdict> judge(const std::map<std::string, double>& misfits, const RunRecord& run, double within,
                             double fails) {
  if (misfits.empty()) return std::nullopt;
  Verdict v;
  v.within = within;
  v.fails = fails;
  v.misfits = misfits;
  v.measure = "relative L2 misfit of the DEM's coarse-grained base-force map against each continuum's base force "
              "averaged with the same kernel (docs/model.md §10)";
  v.best_isotropic = best_of(misfits, run, true);
  v.best_anisotropic = best_of(misfits, run, false);
  v.best = best_of(misfits, run, std::nullopt);
  const auto named = [](const ContinuumMisfit& c) { return continuum_label(c.continuum) + " at " + percent(c.misfit); };
  const std::string isotropic_at = v.best_isotropic ? "isotropic at best " + named(*v.best_isotropic) : "no isotropic continuum";
  if (v.best_isotropic && v.best_isotropic->misfit <= within) {
    v.verdict_class = VerdictClass::isotropic;
    v.text = fmt::format("isotropic elastic within {}: {}", percent(within), named(*v.best_isotropic));
  } else if (v.best_anisotropic && v.best_anisotropic->misfit <= within) {
    v.verdict_class = VerdictClass::anisotropic;
    v.text = fmt::format("anisotropic elastic: {} (within {}); {}", named(*v.best_anisotropic), percent(within),
                         isotropic_at);
  } else if (v.best->misfit <= fails) {
    v.verdict_class = VerdictClass::approximate;
    v.text = fmt::format("elastic within {} only, none within {}: best {}", percent(fails), percent(within),
                         named(*v.best));
  } else {
    v.verdict_class = VerdictClass::none;
    v.text = fmt::format("no continuum within {}: best {}", percent(fails), named(*v.best));
  }
  return v;
}

}  // namespace cvd::compare
