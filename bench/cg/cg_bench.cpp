// Speed of the base-plane response map (bench/cg/RESULTS.md): both states coarse-grained
// on the base grid of the reference box, against the 10 s target for the
// largest box (n = 70, 137200 particles, 994 x 994 points at 0.1 d) on two
// cores, and how the time grows with particles and grid points.
//
//   cvd_cg_bench                    the scaling tables, then the target case
//                                   by both routes (ratio, difference)
//   cvd_cg_bench --n 70 --spacing 0.1 --threads 2    one case, both routes
//   ... --route portable|vector     one route only (tables and cases)
//   ... --dump FILE                 also write the response s_zz (raw doubles)
// Routes: "vector" is the AVX-512 build of the contact loop (dem/cg/
// contact_scatter_avx512.cpp, chosen at run time when the CPU has AVX-512),
// "portable" the plain one: its peer, same numbers to round-off.
// CPU-s is the process CPU time of the timed part (all threads): on a
// loaded machine the figure to compare; on two idle cores the wall time is
// about CPU-s / 2 when both threads run.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "bench/cg/synthetic_fcc.hpp"
#include "dem/cg/coarse_grain.hpp"
#include "dem/cg/grid.hpp"
#include "dem/cg/samples.hpp"

namespace {

using namespace cvd;

struct Timing {
  double seconds = 0;
  double cpu_seconds = 0;  // all threads: under load the figure to compare
  std::size_t points = 0, particles = 0, contacts = 0;
  std::vector<double> szz;  // response s_zz per point
};

std::string dump_path;

Timing base_response(int n, double spacing, int threads, cg::CgRoute route) {
  const dem::Snapshot ini = cg::bench::synthetic_fcc(n, 14, 1), fin = cg::bench::synthetic_fcc(n, 14, 2);
  const double lx = (n - 0.5) * std::sqrt(2.0) + 1.0;
  const cg::Grid base = cg::horizontal_plane("base", 0.0, lx, lx, spacing);
  const cg::Samples samples = cg::Samples::of(cg::lattice_of(base));
  cg::CgOptions opt;
  opt.threads = threads;
  opt.route = route;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const cg::Fields r = cg::response(cg::coarse_grain(fin, samples, opt), cg::coarse_grain(ini, samples, opt));
  Timing t;
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.cpu_seconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
  t.points = base.size();
  t.particles = ini.size();
  t.contacts = ini.contacts.size() + ini.wall_contacts.size();
  t.szz.resize(r.n);
  for (std::size_t k = 0; k < r.n; ++k) t.szz[k] = r.stress(k)[2];
  if (!dump_path.empty()) {
    std::FILE* f = std::fopen(dump_path.c_str(), "wb");
    if (f) {
      std::fwrite(t.szz.data(), sizeof(double), t.szz.size(), f);
      std::fclose(f);
    }
  }
  return t;
}

void row(const std::string& label, const Timing& t, const Timing* ref) {
  std::printf("%-26s %9zu particles %9zu points %8.3f s (%7.3f CPU-s)", label.c_str(), t.particles, t.points,
              t.seconds, t.cpu_seconds);
  if (ref && ref->cpu_seconds > 0)
    std::printf("   x%.2f CPU for x%.2f particles, x%.2f points", t.cpu_seconds / ref->cpu_seconds,
                double(t.particles) / double(ref->particles), double(t.points) / double(ref->points));
  std::printf("\n");
  std::fflush(stdout);
}

// A vector route and the portable one on one case: times, ratio, largest
// difference of the maps.
void both_routes(cg::CgRoute vector, int n, double spacing, int threads, bool target) {
  const Timing fast = base_response(n, spacing, threads, vector);
  row(std::string(cg::cg_route_name(vector)) + " route", fast, nullptr);
  const Timing peer = base_response(n, spacing, threads, cg::CgRoute::portable);
  row("portable route (peer)", peer, nullptr);
  double diff = 0, peak = 0;
  for (std::size_t k = 0; k < fast.szz.size(); ++k) {
    diff = std::max(diff, std::abs(fast.szz[k] - peer.szz[k]));
    peak = std::max(peak, std::abs(peer.szz[k]));
  }
  std::printf("ratio portable / vector: %.2f wall, %.2f CPU; response s_zz max difference / max = %.3g\n",
              peer.seconds / fast.seconds, peer.cpu_seconds / fast.cpu_seconds, peak > 0 ? diff / peak : 0.0);
  if (target)
    std::printf("target 10 s: %s route %.2f s wall, ratio %.2f (%s on this machine now)\n", cg::cg_route_name(vector),
                fast.seconds, fast.seconds / 10.0, fast.seconds < 10.0 ? "met" : "NOT met");
}

}  // namespace

int main(int argc, char** argv) {
  int n = -1, threads = 2;
  double spacing = 0.1;
  std::string route = "both";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--n")) n = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--spacing")) spacing = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--dump")) dump_path = argv[i + 1];
    else if (!std::strcmp(argv[i], "--route")) route = argv[i + 1];
    else {
      std::fprintf(stderr, "usage: %s [--n N] [--spacing H] [--threads T] [--route portable|avx2|avx512|vector|both] [--dump FILE]\n",
                   argv[0]);
      return 2;
    }
  }
  // "vector": the widest vector build this CPU runs; "both": it and the portable peer.
  const cg::CgRoute widest = cg::resolve_cg_route(cg::CgRoute::automatic);
  const bool have_vector = widest != cg::CgRoute::portable;
  std::printf("threads %d (of %d), omega 1, cutoff 3; response = 2 snapshots; vector route: %s\n", threads,
              omp_get_num_procs(), have_vector ? cg::cg_route_name(widest) : "none on this build/CPU (portable only)");
  cg::CgRoute chosen = route == "portable" ? cg::CgRoute::portable
                       : route == "avx2"   ? cg::CgRoute::avx2
                       : route == "avx512" ? cg::CgRoute::avx512
                                           : widest;
  if (!cg::cg_route_available(chosen) || (route == "vector" && !have_vector)) {
    std::fprintf(stderr, "route %s is not available on this build/CPU\n", route.c_str());
    return 2;
  }
  const bool one_route = route != "both" || !have_vector;
  const cg::CgRoute vector_route = chosen;
  if (n > 0) {
    if (one_route)
      row(std::string(cg::cg_route_name(vector_route)) + " route", base_response(n, spacing, threads, vector_route),
          nullptr);
    else
      both_routes(vector_route, n, spacing, threads, n == 70 && spacing == 0.1);
    return 0;
  }
  std::printf("# growth with particles (spacing 0.1 d, the base grid grows with the box), %s route\n",
              cg::cg_route_name(vector_route));
  Timing ref;
  for (int size : {7, 14, 28}) {
    Timing t = base_response(size, 0.1, threads, vector_route);
    row("n = " + std::to_string(size), t, size == 7 ? nullptr : &ref);
    if (size == 7) ref = std::move(t);
  }
  std::printf("# growth with grid points (n = 14)\n");
  for (double h : {0.4, 0.2, 0.1, 0.05}) {
    Timing t = base_response(14, h, threads, vector_route);
    row("spacing " + std::to_string(h).substr(0, 4), t, h == 0.4 ? nullptr : &ref);
    if (h == 0.4) ref = std::move(t);
  }
  std::printf("# target: n = 70 (largest reference box), 0.1 d, under 10 s on two cores\n");
  if (one_route) {
    const Timing big = base_response(70, 0.1, threads, vector_route);
    row("n = 70", big, nullptr);
    std::printf("target 10 s: measured %.2f s, ratio %.2f (%s)\n", big.seconds, big.seconds / 10.0,
                big.seconds < 10.0 ? "met" : "NOT met");
  } else {
    both_routes(vector_route, 70, 0.1, threads, true);
  }
  return 0;
}
