// The quasi-static damped-dynamics reference (load.ramp_steps) on a small
// frictional box, from one settled state: at 1 mg the sudden load of
// docs/model.md §5 overshoots and slips contacts that a rising load keeps stuck,
// so the two dynamics answers differ and the ramped one is the static
// (linear-route) answer; at 0.01 mg, in the linear regime, the path does not
// matter and all three agree.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "tests/static/dem_cli.hpp"

using namespace cvd::static_tests;

namespace {

// 4 x 4 x 8 FCC box (256 particles), mu = 1; the response tolerances scale with the load.
std::string scene(double force, long ramp_steps, const std::string& route) {
  char tol[160];
  // The settle (force 0): 1e-10 mg, as the benchmark's.
  std::snprintf(tol, sizeof tol, "relax_ke_tol = %.17g\nforce_tol = %.17g\n",
                force > 0 ? 1e-20 * force * force : 1e-24, force > 0 ? 1e-8 * force : 1e-10);
  return "[box]\nn = 4\nlayers = 8\n[contact]\nmu = 1\n[load]\nforce = " + std::to_string(force) +
         "\nramp_steps = " + std::to_string(ramp_steps) + "\n[dem]\nroute = \"" + route +
         "\"\nsettle_ke_tol = 1e-24\ncheck_every = 500\nthreads = 1\n" + tol + "[output]\nvtk = false\n";
}

// The change of each particle's base contact force, final - initial [mg].
std::map<long, double> base_force_change(const fs::path& run) {
  const auto a = cvd::dem::read_snapshot((run / "dem" / "initial.snap").string());
  const auto b = cvd::dem::read_snapshot((run / "dem" / "final.snap").string());
  std::map<long, double> d;
  for (const auto& w : b.wall_contacts)
    if (w.wall == 0) d[w.i] += w.force[2];
  for (const auto& w : a.wall_contacts)
    if (w.wall == 0) d[w.i] -= w.force[2];
  return d;
}

// Relative L2 distance of `x` from `ref` over the particles either touches the base with.
double misfit(const std::map<long, double>& x, const std::map<long, double>& ref) {
  double num = 0, den = 0;
  std::map<long, double> all = ref;
  for (const auto& [i, v] : x) all.try_emplace(i, 0.0);
  for (const auto& [i, r] : all) {
    const auto it = x.find(i);
    const double v = it == x.end() ? 0.0 : it->second;
    const auto jt = ref.find(i);
    const double w = jt == ref.end() ? 0.0 : jt->second;
    num += (v - w) * (v - w);
    den += w * w;
  }
  return std::sqrt(num / den);
}

struct Answers {
  double sudden_vs_ramped, ramped_vs_static, sudden_vs_static;
};

Answers responses(const fs::path& settled, double force) {
  std::map<std::string, std::map<long, double>> maps;
  for (const auto& [name, ramp, route] : {std::tuple<const char*, long, const char*>{"sudden", 0, "dynamics"},
                                          {"ramped", 20000, "dynamics"},
                                          {"static", 0, "linear"}}) {
    const fs::path dir = scene_dir(std::string("ramp_") + name, scene(force, ramp, route));
    const auto r = run_dem(dir, "run", "--settled-from '" + settled.string() + "'");
    EXPECT_EQ(r.status, 0) << r.output;
    const auto s = read_summary(dir / "run");
    EXPECT_EQ(s["load"]["ramp_steps"], ramp);
    EXPECT_FALSE(s.contains("route_stages") && s["route_stages"].dump().find("\"fell_back_to_dynamics\":true") !=
                                                   std::string::npos)
        << name << " fell back";
    maps[name] = base_force_change(dir / "run");
    fs::remove_all(dir);
  }
  const Answers a{misfit(maps["sudden"], maps["ramped"]), misfit(maps["ramped"], maps["static"]),
                  misfit(maps["sudden"], maps["static"])};
  std::printf("F = %g mg: base force change, sudden vs ramped %.3e, ramped vs linear %.3e, sudden vs linear %.3e\n",
              force, a.sudden_vs_ramped, a.ramped_vs_static, a.sudden_vs_static);
  return a;
}

}  // namespace

TEST(QuasiStaticReference, RampedDynamicsIsTheStaticAnswerWhereTheSuddenLoadSlipsContacts) {
  const fs::path src = scene_dir("ramp_settle", scene(0, 0, "dynamics"));
  const auto r = run_dem(src, "run", "--keep-settled");
  ASSERT_EQ(r.status, 0) << r.output;
  // Measured: sudden vs ramped 5.7e-2, ramped vs linear 1.1e-6.
  const Answers big = responses(src / "run", 1.0);
  EXPECT_GT(big.sudden_vs_ramped, 1e-2);
  EXPECT_GT(big.sudden_vs_static, 1e-2);
  EXPECT_LT(big.ramped_vs_static, 1e-4);
  // Measured: 2.1e-4, 9.9e-5 and 1.3e-4: the path does not matter in the linear regime.
  const Answers small = responses(src / "run", 0.01);
  EXPECT_LT(small.sudden_vs_ramped, 1e-3);
  EXPECT_LT(small.ramped_vs_static, 1e-3);
  EXPECT_LT(small.sudden_vs_static, 1e-3);
  fs::remove_all(src);
}
