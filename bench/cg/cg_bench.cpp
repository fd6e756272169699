// Speed of the base-plane response map (issue 4): both states coarse-grained
// on the base grid of the reference box, against the 10 s target for the
// largest box (n = 70, 137200 particles, 994 x 994 points at 0.1 d) on two
// cores, and how the time grows with particles and grid points.
//
//   cvd_cg_bench                    the scaling tables and the target case
//   cvd_cg_bench --n 70 --spacing 0.1 --threads 2    one case
//   ... --dump FILE     also write the response s_zz (raw doubles) to FILE
// CPU-s is the process CPU time of the timed part (all threads): on a
// loaded machine the figure to compare; the wall time on two idle cores is
// about CPU-s / 2 when both threads run. CVD_CG_NATIVE=ON (AVX-512 route)
// is the configuration the 10 s target is meant for.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <cstring>
#include <string>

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
  double checksum = 0;
};

std::string dump_path;

Timing base_response(int n, double spacing, int threads) {
  const dem::Snapshot ini = cg::bench::synthetic_fcc(n, 14, 1), fin = cg::bench::synthetic_fcc(n, 14, 2);
  const double lx = (n - 0.5) * std::sqrt(2.0) + 1.0;
  const cg::Grid base = cg::horizontal_plane("base", 0.0, lx, lx, spacing);
  const cg::Samples samples = cg::Samples::of(cg::lattice_of(base));
  cg::CgOptions opt;
  opt.threads = threads;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const cg::Fields r = cg::response(cg::coarse_grain(fin, samples, opt), cg::coarse_grain(ini, samples, opt));
  Timing t;
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.cpu_seconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
  if (!dump_path.empty()) {  // s_zz of the response at every point, for comparing builds
    std::FILE* f = std::fopen(dump_path.c_str(), "wb");
    for (std::size_t k = 0; k < r.n; ++k) {
      const double v = r.stress(k)[2];
      std::fwrite(&v, sizeof v, 1, f);
    }
    std::fclose(f);
  }
  t.points = base.size();
  t.particles = ini.size();
  t.contacts = ini.contacts.size() + ini.wall_contacts.size();
  for (std::size_t k = 0; k < r.n; k += 101) t.checksum += r.stress(k)[2];
  return t;
}

void row(const char* label, const Timing& t, const Timing* ref) {
  std::printf("%-22s %9zu particles %9zu points %8.3f s (%7.3f CPU-s)", label, t.particles, t.points, t.seconds,
              t.cpu_seconds);
  if (ref && ref->seconds > 0)
    std::printf("   x%.2f time for x%.2f particles, x%.2f points", t.seconds / ref->seconds,
                double(t.particles) / double(ref->particles), double(t.points) / double(ref->points));
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int n = -1, threads = 2;
  double spacing = 0.1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--n")) n = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--spacing")) spacing = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--dump")) dump_path = argv[i + 1];
    else {
      std::fprintf(stderr, "usage: %s [--n N] [--spacing H] [--threads T] [--dump FILE]\n", argv[0]);
      return 2;
    }
  }
  std::printf("threads %d (of %d), omega 1, cutoff 3; response = 2 snapshots; row form: %s\n", threads,
              omp_get_num_procs(), cg::engine_row_is_vectorised() ? "AVX-512 (CVD_CG_NATIVE)" : "portable");
  if (n > 0) {
    row("case", base_response(n, spacing, threads), nullptr);
    return 0;
  }
  std::printf("# growth with particles (spacing 0.1 d, the base grid grows with the box)\n");
  Timing ref;
  for (int size : {7, 14, 28}) {
    const Timing t = base_response(size, 0.1, threads);
    row(("n = " + std::to_string(size)).c_str(), t, size == 7 ? nullptr : &ref);
    if (size == 7) ref = t;
  }
  std::printf("# growth with grid points (n = 14)\n");
  for (double h : {0.4, 0.2, 0.1, 0.05}) {
    const Timing t = base_response(14, h, threads);
    row(("spacing " + std::to_string(h).substr(0, 4)).c_str(), t, h == 0.4 ? nullptr : &ref);
    if (h == 0.4) ref = t;
  }
  std::printf("# target: n = 70 (largest reference box), 0.1 d, under 10 s on two cores\n");
  const Timing big = base_response(70, 0.1, threads);
  row("n = 70", big, nullptr);
  std::printf("target 10 s: measured %.2f s, ratio %.2f (%s)\n", big.seconds, big.seconds / 10.0,
              big.seconds < 10.0 ? "met" : "NOT met");
  return 0;
}
