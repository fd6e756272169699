// The verdict's rule (docs/model.md §10) on misfits whose class is known
// from the stated thresholds, and the fields of metrics.json it reads.
#include "compare/verdict.hpp"

#include <gtest/gtest.h>

#include "compare/metrics.hpp"

namespace cvd::compare {
namespace {

RunRecord isotropic_scene_run() {
  RunRecord r;
  r.fem_labels = {{"fem", "isotropic"}, {"fem_lattice", "lattice"}};
  return r;
}

TEST(Verdict, IsotropicWhenAnIsotropicContinuumIsWithinFivePercent) {
  const auto v = judge({{"boussinesq", 0.31}, {"layer", 0.049}, {"fem_lattice", 0.01}}, isotropic_scene_run());
  ASSERT_TRUE(v);
  // Isotropic wins although the cubic solid is closer: the simpler solid suffices.
  EXPECT_EQ(v->verdict_class, VerdictClass::isotropic);
  EXPECT_EQ(v->best_isotropic->continuum, "layer");
  EXPECT_EQ(v->best_anisotropic->continuum, "fem_lattice");
  EXPECT_EQ(v->best->continuum, "fem_lattice");
  EXPECT_NE(v->text.find("isotropic elastic within 5%"), std::string::npos) << v->text;
  EXPECT_NE(v->text.find("4.9%"), std::string::npos) << v->text;
}

TEST(Verdict, AnisotropicWhenOnlyACubicSolidIsWithinFivePercent) {
  const auto v = judge({{"boussinesq", 0.4}, {"fem", 0.3}, {"fitted_cubic", 0.03}, {"fitted_isotropic", 0.12}},
                       isotropic_scene_run());
  ASSERT_TRUE(v);
  EXPECT_EQ(v->verdict_class, VerdictClass::anisotropic);
  EXPECT_EQ(v->best_anisotropic->continuum, "fitted_cubic");
  EXPECT_EQ(v->best_isotropic->continuum, "fitted_isotropic");
  EXPECT_NE(v->text.find("anisotropic elastic"), std::string::npos) << v->text;
  EXPECT_NE(v->text.find("12%"), std::string::npos) << v->text;  // the best isotropic one named with its misfit
}

TEST(Verdict, ApproximateBetweenTheThresholdsAndNoneBeyond) {
  const auto approx = judge({{"fem", 0.06}, {"fem_lattice", 0.19}}, isotropic_scene_run());
  ASSERT_TRUE(approx);
  EXPECT_EQ(approx->verdict_class, VerdictClass::approximate);
  EXPECT_EQ(approx->best->continuum, "fem");
  const auto none = judge({{"fem", 0.21}, {"fem_lattice", 0.35}}, isotropic_scene_run());
  ASSERT_TRUE(none);
  EXPECT_EQ(none->verdict_class, VerdictClass::none);
  EXPECT_NE(none->text.find("no continuum within 20%"), std::string::npos) << none->text;
  // The thresholds are inclusive: exactly 5 % is within.
  EXPECT_EQ(judge({{"fem", 0.05}}, isotropic_scene_run())->verdict_class, VerdictClass::isotropic);
  EXPECT_FALSE(judge({}, isotropic_scene_run()));
}

TEST(Verdict, TheScenesOwnSolidCountsAsCubicWhenTheSceneAskedForOne) {
  RunRecord cubic;
  cubic.fem_labels = {{"fem", "cubic"}};
  EXPECT_FALSE(continuum_is_isotropic("fem", cubic));
  EXPECT_TRUE(continuum_is_isotropic("fem", isotropic_scene_run()));
  const auto v = judge({{"fem", 0.02}, {"layer", 0.3}}, cubic);
  EXPECT_EQ(v->verdict_class, VerdictClass::anisotropic);
}

// The misfits come from the like-with-like fields: the DEM base-force map
// against the kernel-smoothed references, each FEM variant's smoothed
// reactions against the DEM map, and cvd fit's base-map misfits.
TEST(Verdict, MisfitsAreTheBaseForceMapsLikeWithLikeFields) {
  ComparisonMetrics m;
  auto& sources = m.base_force.sources.emplace();
  sources["dem"].own.misfit = std::map<std::string, Misfit>{{"boussinesq_cg", {0.11, 0.2}}, {"layer_cg", {0.07, 0.1}}};
  sources["dem"].point_references.emplace().misfit = std::map<std::string, Misfit>{{"boussinesq", {0.9, 0.9}}};
  BaseForceProfileMetrics smoothed;
  smoothed.dem_misfit = Misfit{0.05, 0.08};
  sources["fem"].smoothed = smoothed;
  smoothed.dem_misfit = Misfit{0.04, 0.06};
  sources["fem_lattice"].smoothed = smoothed;
  sources["fem_fitted"].own.dem_profile_misfit = OptionalMisfit{Misfit{0.5, 0.5}};  // raw traction: not weighed
  RunRecord run = isotropic_scene_run();
  run.fitted_in_box = nlohmann::json{{"isotropic", {{"misfit", 0.2}, {"base_misfit", 0.03}}},
                                     {"cubic", {{"misfit", 0.1}, {"base_misfit", 0.02}}}};
  const std::map<std::string, double> got = continuum_misfits(m, run);
  const std::map<std::string, double> want = {{"boussinesq", 0.11}, {"layer", 0.07},          {"fem", 0.05},
                                              {"fem_lattice", 0.04}, {"fitted_isotropic", 0.03}, {"fitted_cubic", 0.02}};
  EXPECT_EQ(got, want);
}

// metrics.json's verdict reads back through its records, class included.
TEST(Verdict, JsonRoundTrip) {
  const Verdict v = *judge({{"fem", 0.3}, {"fem_lattice", 0.04}}, isotropic_scene_run());
  const nlohmann::json j = v;
  EXPECT_EQ(j["class"], "anisotropic");
  EXPECT_TRUE(j["best_isotropic"].is_object());
  const Verdict back = j.get<Verdict>();
  EXPECT_EQ(back.verdict_class, v.verdict_class);
  EXPECT_EQ(back.text, v.text);
  EXPECT_EQ(back.misfits, v.misfits);
  EXPECT_EQ(back.best->continuum, "fem_lattice");
  nlohmann::json bad = j;
  bad["class"] = "elastic";
  EXPECT_THROW(bad.get<Verdict>(), std::exception);
}

}  // namespace
}  // namespace cvd::compare
