#include "app/budget.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "dem/cg/grid.hpp"
#include "dem/derived.hpp"

namespace cvd::app {
namespace {

// Per-item memory, from the data structures (upper-side round numbers):
// a DEM particle holds 18 doubles of state, its half of ~6 listed pairs
// with 3 history doubles each, wall lists, the kernel's block copy and two
// snapshots with their contacts (tests/dem: the 137200-particle box stays
// under 1 GiB in all).
constexpr double dem_bytes_per_particle = 4096;
// A snapshot read back by a later stage: state and ~6 contact records of ~80 bytes.
constexpr double snapshot_bytes_per_particle = 1024;
// A grid point: the contact (9), kinetic (6) and density (1) fields of two
// states, the response, and its CSV and VTK text.
constexpr double bytes_per_grid_point = 512;
// A cell of the gmsh/deal.II mesh and its bookkeeping.
constexpr double bytes_per_cell = 2048;
// A degree of freedom: a row of the sparse stiffness matrix (3 (2p+1)^3
// entries of 12 bytes for Q_p in 3D), the AMG hierarchy and the vectors,
// about 2.5 times the matrix.
double bytes_per_dof(int degree) {
  const double couplings = 3 * std::pow(2.0 * degree + 1, 3);
  return 2.5 * 12 * couplings;
}
// A radial profile bin (sums, counts, the model's values).
constexpr double bytes_per_profile_bin = 64;

double limit_set = std::numeric_limits<double>::infinity();

double physical_memory() {
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size)
                               : std::numeric_limits<double>::infinity();
}

// Cells along one axis of a graded mesh (fem/grading.hpp): the fine zone of
// half-width w at h0 on both sides of the axis, a geometric transition by
// the ratio 1.3 up to h1, then h1 to the ends.
double graded_cells(double side, double h0, double h1, double w) {
  const double fine = std::min(w, side / 2);
  const double transition = h1 > h0 ? std::log(h1 / h0) / std::log(1.3) : 0;
  return std::max(1.0, 2 * (fine / h0 + transition) + std::max(0.0, side - 2 * fine) / h1);
}

}  // namespace

double StageEstimate::bytes() const {
  double b = 0;
  for (const auto& i : items) b += i.bytes;
  return b;
}

const WorkItem& StageEstimate::largest() const {
  return *std::max_element(items.begin(), items.end(),
                           [](const WorkItem& a, const WorkItem& b) { return a.bytes < b.bytes; });
}

std::vector<StageEstimate> estimate_stages(const Scene& scene) {
  const auto& b = scene.dem.box;
  const auto d = dem::derive(scene.dem);
  const double particles = 2.0 * b.nx * b.ny * b.layers;  // in double: never overflows
  const std::string box_key = "box.layers";
  std::vector<StageEstimate> stages;

  stages.push_back({"dem", {{box_key, "particles", particles, particles * dem_bytes_per_particle}}});

  // Grid points of every requested grid (dem/cg/grid.hpp), counted in double.
  const double h = scene.cg.spacing;
  const double nx = cg::grid_intervals(d.lx, h) + 1, ny = cg::grid_intervals(d.ly, h) + 1,
               nz = cg::grid_intervals(d.top_height, h) + 1;
  const double planes = (scene.cg.base ? 1.0 : 0.0) + static_cast<double>(scene.cg.layers.size()) +
                        static_cast<double>(scene.cg.heights.size());
  double points = planes * nx * ny;
  if (scene.cg.side_walls) points += 2 * ny * nz + 2 * nx * nz;
  if (scene.cg.central_slice) points += nx * nz;
  const double sweeps = 1.0 + static_cast<double>(scene.cg.omega_sweep.size());
  const WorkItem grid{"cg.spacing", "grid points", points, points * bytes_per_grid_point * sweeps};
  stages.push_back({"cg", {{box_key, "particles", particles, particles * 2 * snapshot_bytes_per_particle}, grid}});

  if (scene.fem.enabled) {
    // fem/box_problem.cpp: the fine zone is 1.5 load radii; the vertical
    // size defaults to min(element_size, H/12).
    const auto& f = scene.fem;
    const double h1 = f.element_size, h0 = std::min(f.load_element_size, h1), w = 1.5 * f.load_radius;
    const double hz = f.vertical_element_size > 0 ? f.vertical_element_size : std::min(h1, d.top_height / 12);
    const double coarse = graded_cells(d.lx, h0, h1, w) * graded_cells(d.ly, h0, h1, w) *
                          std::max(1.0, graded_cells(2 * d.top_height, h0, hz, w) / 2);
    const double refined = std::pow(8.0, f.global_refinements);
    // Each load refinement splits the cells under the disc (a few per
    // cell of the fine zone) into 8; each adaptive cycle adds at most
    // about as many cells as there are (Kelly marking of a fraction).
    const double under_load = std::pow(2 * w / h0, 2) * std::max(1.0, w / h0);
    const double cells = (coarse + under_load * (std::pow(8.0, f.load_refinements) - 1)) * refined *
                         std::pow(2.0, f.adaptive_cycles);
    const double dofs = 3 * cells * std::pow(f.degree, 3);
    std::string cells_key = "fem.element_size";
    if (f.global_refinements > 0 && refined >= 8) cells_key = "fem.global_refinements";
    else if (f.load_refinements > 0 && under_load * std::pow(8.0, f.load_refinements) > coarse)
      cells_key = "fem.load_refinements";
    else if (f.adaptive_cycles > 4) cells_key = "fem.adaptive_cycles";
    else if (h0 < h1 && std::pow(2 * w / h0, 3) > d.lx * d.ly * d.top_height / (h1 * h1 * hz))
      cells_key = "fem.load_element_size";
    stages.push_back({"fem",
                      {{cells_key, "FEM cells", cells, cells * bytes_per_cell},
                       {cells_key, "FEM degrees of freedom", dofs, dofs * bytes_per_dof(f.degree)},
                       {grid.key, "grid points", points, points * bytes_per_grid_point}}});
  }

  const double bins = 0.5 * std::min(d.lx, d.ly) / scene.compare.profile_bin + 1;
  stages.push_back({"compare",
                    {{"compare.profile_bin", "profile bins", bins, bins * bytes_per_profile_bin},
                     {grid.key, "grid points", points, points * bytes_per_grid_point}}});
  return stages;
}

double memory_limit() { return std::min(physical_memory(), limit_set); }

void set_memory_limit(double bytes) { limit_set = bytes; }

bool memory_limit_is_set() { return limit_set < physical_memory(); }

std::string format_bytes(double bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024 && u < 6) bytes /= 1024, ++u;
  return u == 0 ? fmt::format("{:.0f} bytes", bytes) : fmt::format("{:.3g} {}", bytes, units[u]);
}

}  // namespace cvd::app
