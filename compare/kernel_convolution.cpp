#include "compare/kernel_convolution.hpp"

#include <fftw3.h>

#include <cmath>
#include <complex>
#include <stdexcept>

#include "dem/cg/gaussian_kernel.hpp"

namespace cvd::compare {

int fft_friendly_size(int m) {
  for (int n = std::max(1, m);; ++n) {
    int r = n;
    for (int p : {2, 3, 5, 7})
      while (r % p == 0) r /= p;
    if (r == 1) return n;
  }
}

struct KernelConvolution::Impl {
  PlaneLattice grid;
  double radius = 3, radius2 = 9, inv_w2 = 1, norm = 0;  // c w, (c w)^2, 1/w^2, norm_3d (dem/cg/gaussian_kernel.hpp)
  int components = 1, px = 1, py = 1, mx = 0, my = 0;
  std::size_t n_real = 0, n_complex = 0;
  double* real = nullptr;
  fftw_complex* kernel_spectrum = nullptr;
  fftw_complex* spectrum = nullptr;
  std::vector<fftw_complex*> sums;  // per component
  fftw_plan forward = nullptr, backward = nullptr;

  ~Impl() {
    if (forward) fftw_destroy_plan(forward);
    if (backward) fftw_destroy_plan(backward);
    fftw_free(real);
    fftw_free(kernel_spectrum);
    fftw_free(spectrum);
    for (auto* s : sums) fftw_free(s);
  }
};

KernelConvolution::KernelConvolution(const PlaneLattice& g, double omega, double cutoff, int components)
    : impl_(std::make_unique<Impl>()) {
  if (!(g.hx > 0) || !(g.hy > 0) || g.nx < 1 || g.ny < 1 || components < 1)
    throw std::invalid_argument("KernelConvolution: empty grid or no components");
  Impl& s = *impl_;
  s.grid = g;
  s.radius = cutoff * omega;
  s.radius2 = s.radius * s.radius;
  s.inv_w2 = 1.0 / (omega * omega);
  s.norm = cg::gaussian::norm_3d(omega, cutoff);
  s.components = components;
  // Taps reach |di| hx < c w; padding by that reach (plus one) keeps the
  // wrapped-around taps on zeros.
  s.mx = static_cast<int>(std::floor(s.radius / g.hx)) + 1;
  s.my = static_cast<int>(std::floor(s.radius / g.hy)) + 1;
  s.px = fft_friendly_size(g.nx + s.mx);
  s.py = fft_friendly_size(g.ny + s.my);
  s.n_real = static_cast<std::size_t>(s.px) * static_cast<std::size_t>(s.py);
  s.n_complex = static_cast<std::size_t>(s.px / 2 + 1) * static_cast<std::size_t>(s.py);
  s.real = fftw_alloc_real(s.n_real);
  s.kernel_spectrum = fftw_alloc_complex(s.n_complex);
  s.spectrum = fftw_alloc_complex(s.n_complex);
  if (!s.real || !s.kernel_spectrum || !s.spectrum) throw std::bad_alloc();
  for (int c = 0; c < components; ++c) {
    s.sums.push_back(fftw_alloc_complex(s.n_complex));
    if (!s.sums.back()) throw std::bad_alloc();
    for (std::size_t k = 0; k < s.n_complex; ++k) s.sums.back()[k][0] = s.sums.back()[k][1] = 0;
  }
  // FFTW_ESTIMATE: the plan does not depend on timings, so a rerun gives the same bits.
  s.forward = fftw_plan_dft_r2c_2d(s.py, s.px, s.real, s.spectrum, FFTW_ESTIMATE);
  s.backward = fftw_plan_dft_c2r_2d(s.py, s.px, s.spectrum, s.real, FFTW_ESTIMATE);
  if (!s.forward || !s.backward) throw std::runtime_error("KernelConvolution: no FFTW plan");
}

KernelConvolution::~KernelConvolution() = default;

int KernelConvolution::padded_nx() const { return impl_->px; }
int KernelConvolution::padded_ny() const { return impl_->py; }

void KernelConvolution::add_plane(double t, double weight, const double* values, std::size_t stride) {
  Impl& s = *impl_;
  const PlaneLattice& g = s.grid;
  if (t * t >= s.radius2) return;  // the sphere misses this plane
  // The kernel's taps, centred at (0, 0) with negative offsets wrapped.
  std::fill(s.real, s.real + s.n_real, 0.0);
  const double scale = weight * g.hx * g.hy;
  for (int dj = -s.my; dj <= s.my; ++dj)
    for (int di = -s.mx; di <= s.mx; ++di) {
      const double x = di * g.hx, y = dj * g.hy;
      const double w = cg::gaussian::truncated_weight(x * x + y * y + t * t, s.radius2, s.inv_w2, s.norm);
      if (w == 0) continue;
      const std::size_t i = static_cast<std::size_t>((di + s.px) % s.px);
      const std::size_t j = static_cast<std::size_t>((dj + s.py) % s.py);
      s.real[i + static_cast<std::size_t>(s.px) * j] = scale * w;
    }
  fftw_execute_dft_r2c(s.forward, s.real, s.kernel_spectrum);
  // Trapezoid weights: half on the edge rows and columns.
  auto edge = [](int i, int n) { return (i == 0 || i == n - 1) && n > 1 ? 0.5 : 1.0; };
  for (int c = 0; c < s.components; ++c) {
    std::fill(s.real, s.real + s.n_real, 0.0);
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t p = static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nx) * j;
        s.real[static_cast<std::size_t>(i) + static_cast<std::size_t>(s.px) * j] =
            values[p * stride + static_cast<std::size_t>(c)] * edge(i, g.nx) * edge(j, g.ny);
      }
    fftw_execute_dft_r2c(s.forward, s.real, s.spectrum);
    fftw_complex* sum = s.sums[static_cast<std::size_t>(c)];
    for (std::size_t k = 0; k < s.n_complex; ++k) {
      const double a = s.kernel_spectrum[k][0], b = s.kernel_spectrum[k][1];
      const double x = s.spectrum[k][0], y = s.spectrum[k][1];
      sum[k][0] += a * x - b * y;
      sum[k][1] += a * y + b * x;
    }
  }
}

std::vector<double> KernelConvolution::result(int component) const {
  const Impl& s = *impl_;
  if (component < 0 || component >= s.components) throw std::out_of_range("KernelConvolution: component");
  // c2r overwrites its input: transform a copy.
  const fftw_complex* sum = s.sums[static_cast<std::size_t>(component)];
  for (std::size_t k = 0; k < s.n_complex; ++k) {
    s.spectrum[k][0] = sum[k][0];
    s.spectrum[k][1] = sum[k][1];
  }
  fftw_execute_dft_c2r(s.backward, s.spectrum, s.real);
  const double inv = 1.0 / static_cast<double>(s.n_real);
  const PlaneLattice& g = s.grid;
  std::vector<double> out(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      out[static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nx) * j] =
          s.real[static_cast<std::size_t>(i) + static_cast<std::size_t>(s.px) * j] * inv;
  return out;
}

}  // namespace cvd::compare
