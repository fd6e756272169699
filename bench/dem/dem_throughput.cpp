// Throughput of the DEM engine: a square box of N lattice constants, L
// layers, friction mu, S steps from rest on the lattice (the LAMMPS
// comparison scene), T threads. Prints particle-steps per second and the
// peak memory.
//   dem_throughput N LAYERS MU STEPS THREADS
// CVD_DEM_KERNEL=portable|avx2|avx512 picks the pair kernel's variant
// (default: the best this CPU has).
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "app/scene.hpp"
#include "dem/engine.hpp"
#include "dem/packing.hpp"

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s N LAYERS MU STEPS THREADS\n", argv[0]);
    return 2;
  }
  const std::string toml = std::string("[box]\nn = ") + argv[1] + "\nlayers = " + argv[2] +
                           "\n[contact]\nmu = " + argv[3] + "\n";
  const auto scene = cvd::app::parse_scene_string(toml, "<bench>");
  const long steps = std::atol(argv[4]);
  const int threads = std::atoi(argv[5]);
  cvd::dem::Engine e(scene.dem, cvd::dem::fcc_packing(scene.dem), threads);
  if (const char* k = std::getenv("CVD_DEM_KERNEL")) {
    const std::string route = k;
    using cvd::dem::KernelRoute;
    e.set_kernel_route(route == "portable" ? KernelRoute::portable
                       : route == "avx2"   ? KernelRoute::avx2
                       : route == "avx512" ? KernelRoute::avx512
                                           : KernelRoute::automatic);
  }
  e.setup();
  const auto t0 = std::chrono::steady_clock::now();
  e.run(steps);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double n = static_cast<double>(e.particles().size());
  std::printf("cvd: %.0f particles, %ld steps, %d threads: %.3f s, %.4g particle-steps/s, "
              "%ld list builds, peak memory %.1f MiB, %s kernel\n",
              n, steps, e.threads(), s, n * static_cast<double>(steps) / s, e.neighbours().builds(),
              static_cast<double>(ru.ru_maxrss) / 1024.0,
              cvd::dem::kernel_route_name(e.kernel_route()));
  return 0;
}
