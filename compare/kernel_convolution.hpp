#pragma once
// The in-plane part of the 3-D CG kernel average (docs/model.md §6, §8) as
// an FFT convolution. The average at node (i, j) of a plane grid is
//   sum_k sum_(di,dj) W_k hx hy phi_c(di hx, dj hy, t_k) e_(i+di) e_(j+dj) f_k(i+di, j+dj),
// over the depth nodes t_k (weights W_k) and the taps inside the cutoff
// sphere, with phi_c the DEM's truncated kernel (dem/cg/gaussian_kernel.hpp), the
// trapezoid weights e = 1/2 on the grid's edge rows and columns, and nothing
// outside the grid. Summed directly it costs the disc's tap count (~2800 at
// w = 1 d, c = 3, h = 0.1 d) per node and depth node; here every depth node
// costs one FFT of the kernel and one per component, summed in Fourier
// space, and one inverse FFT per component at the end: the same sum to
// round-off (tests/compare/kernel_convolution_test.cpp), at O(N log N) per
// plane. The FEM's stress averages (fem/kernel_averaging.hpp) and the
// comparison's reference averages (compare/map_smoothing.hpp) both use it.
// The grid is zero-padded by the kernel's reach, so the circular
// convolution is the linear one on the grid.
#include <cstddef>
#include <memory>
#include <vector>

namespace cvd::compare {

// A uniform plane grid: nodes (i hx, j hy), i < nx, j < ny, values at i + nx j.
struct PlaneLattice {
  double hx = 1, hy = 1;
  int nx = 1, ny = 1;
};

class KernelConvolution {
 public:
  // omega, cutoff: the CG kernel (docs/model.md §6); components: values per node.
  KernelConvolution(const PlaneLattice& lattice, double omega, double cutoff, int components);
  ~KernelConvolution();
  KernelConvolution(const KernelConvolution&) = delete;
  KernelConvolution& operator=(const KernelConvolution&) = delete;

  // Adds the plane at offset t from the target plane with depth weight W:
  // component c of node p is values[p * stride + c].
  void add_plane(double t, double weight, const double* values, std::size_t stride);

  // The sum so far, component c at node i + nx j.
  std::vector<double> result(int component) const;

  // Padded transform size (for the record).
  int padded_nx() const;
  int padded_ny() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The smallest n >= m whose only prime factors are 2, 3, 5 and 7 (fast FFT sizes).
int fft_friendly_size(int m);

}  // namespace cvd::compare
