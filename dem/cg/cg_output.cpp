#include "dem/cg/cg_output.hpp"
#include "common/csv_number.hpp"
#include "common/atomic_file.hpp"
#include "dem/vtk_xml_file.hpp"

#include <fmt/format.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkXMLImageDataWriter.h>

#include <cmath>
#include <stdexcept>

namespace cvd::cg {
namespace {

// The Cartesian axis a lattice axis runs along, or -1 when it is oblique.
int cartesian_axis(const Vec3& a) {
  const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  for (int c = 0; c < 3; ++c)
    if (std::abs(std::abs(a[c]) - n) <= 1e-12 * n && a[c] > 0) return c;
  return -1;
}

// Node order of a lattice mapped onto a vtkImageData (x fastest).
struct ImageLayout {
  int dims[3] = {1, 1, 1};
  double spacing[3] = {1, 1, 1};
  std::vector<vtkIdType> vtk_index;  // per lattice node
};

ImageLayout layout_of(const Lattice& L) {
  ImageLayout im;
  int axis_of[3];
  bool used[3] = {false, false, false};
  for (int a = 0; a < 3; ++a) {
    axis_of[a] = cartesian_axis(L.axis[a]);
    if (axis_of[a] < 0 || used[axis_of[a]])
      throw std::invalid_argument(".vti output needs a lattice along the coordinate axes");
    used[axis_of[a]] = true;
    im.dims[axis_of[a]] = L.n[a];
    im.spacing[axis_of[a]] = std::sqrt(L.axis[a][0] * L.axis[a][0] + L.axis[a][1] * L.axis[a][1] +
                                       L.axis[a][2] * L.axis[a][2]);
  }
  im.vtk_index.resize(L.size());
  std::size_t k = 0;
  for (int c2 = 0; c2 < L.n[2]; ++c2)
    for (int c1 = 0; c1 < L.n[1]; ++c1)
      for (int c0 = 0; c0 < L.n[0]; ++c0) {
        int idx[3] = {0, 0, 0};
        idx[axis_of[0]] = c0;
        idx[axis_of[1]] = c1;
        idx[axis_of[2]] = c2;
        im.vtk_index[k++] = idx[0] + static_cast<vtkIdType>(im.dims[0]) * (idx[1] + static_cast<vtkIdType>(im.dims[1]) * idx[2]);
      }
  return im;
}

// The lattice's nodes as an image, with no arrays yet.
vtkSmartPointer<vtkImageData> empty_image(const Lattice& L, const ImageLayout& im) {
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(im.dims);
  image->SetSpacing(im.spacing);
  image->SetOrigin(L.origin.data());
  return image;
}

// A grid as .vti: raw, uncompressed appended data. VTK's default zlib took a
// third of the CPU of `cvd cg` on the largest box and saved 6% (double
// fields hardly compress).
void write_image(const std::string& path, vtkImageData* image) {
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToNone();
  dem::write_vtk_xml(*writer, image, path);
}

vtkSmartPointer<vtkDoubleArray> new_array(const std::string& name, int components, vtkIdType tuples,
                                          const std::vector<const char*>& component_names = {}) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name.c_str());
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(tuples);
  for (std::size_t c = 0; c < component_names.size(); ++c)
    a->SetComponentName(static_cast<vtkIdType>(c), component_names[c]);
  return a;
}

}  // namespace

void write_field_csv(const std::string& path, const std::vector<Vec3>& points, const Fields& r) {
  if (r.n != points.size()) throw std::invalid_argument("write_field_csv: field and point counts differ");
  std::string text = "x,y,z,s_xx,s_yy,s_zz,s_xy,s_xz,s_yz\n";
  text.reserve(text.size() + r.n * 120);
  for (std::size_t k = 0; k < r.n; ++k) {
    const Vec3& p = points[k];
    const Sym6 s = r.stress(k);
    append_csv_row(text, {p[0], p[1], p[2], s[0], s[1], s[2], s[3], s[4], s[5]});
  }
  write_text_atomically(path, text);
}

void write_field_csv(const std::string& path, const Grid& grid, const Fields& r) {
  write_field_csv(path, grid.points(), r);
}

void write_field_vti(const std::string& path, const Lattice& L, const Fields& ini, const Fields& fin) {
  const ImageLayout im = layout_of(L);
  const auto image = empty_image(L, im);
  const auto n = static_cast<vtkIdType>(L.size());
  const Fields res = response(fin, ini);
  const std::vector<const char*> tensor_names = {"XX", "YY", "ZZ", "XY", "YZ", "XZ"};
  auto add_stage = [&](const Fields& f, const std::string& stage) {
    auto stress = new_array("stress_" + stage, 6, n, tensor_names);
    auto anti = new_array("antisymmetric_" + stage, 3, n, {"yz", "xz", "xy"});
    for (std::size_t k = 0; k < L.size(); ++k) {
      const Sym6 s = f.stress(k);
      const double vtk_order[6] = {s[0], s[1], s[2], s[3], s[5], s[4]};
      stress->SetTypedTuple(im.vtk_index[k], vtk_order);
      const auto a = f.antisymmetric(k);
      anti->SetTypedTuple(im.vtk_index[k], a.data());
    }
    image->GetPointData()->AddArray(stress);
    image->GetPointData()->AddArray(anti);
    if (!f.density.empty()) {
      auto rho = new_array("density_" + stage, 1, n);
      for (std::size_t k = 0; k < L.size(); ++k) rho->SetValue(im.vtk_index[k], f.density[k]);
      image->GetPointData()->AddArray(rho);
    }
    if (!f.kinetic.empty()) {
      auto kin = new_array("kinetic_stress_" + stage, 6, n, tensor_names);
      for (std::size_t k = 0; k < L.size(); ++k) {
        const double* s = f.kinetic.data() + 6 * k;
        const double vtk_order[6] = {s[0], s[1], s[2], s[3], s[5], s[4]};
        kin->SetTypedTuple(im.vtk_index[k], vtk_order);
      }
      image->GetPointData()->AddArray(kin);
    }
  };
  add_stage(ini, "initial");
  add_stage(fin, "final");
  add_stage(res, "response");
  auto szz = new_array("s_zz_response", 1, n);
  for (std::size_t k = 0; k < L.size(); ++k) szz->SetValue(im.vtk_index[k], res.stress(k)[2]);
  image->GetPointData()->AddArray(szz);
  image->GetPointData()->SetActiveScalars("s_zz_response");
  write_image(path, image);
}

void write_wall_csv(const std::string& path, const WallMap& r) {
  const Vec3 n = inward_normal(r.wall);
  const bool base = r.wall == 0;
  std::string text = base ? "x,y,f_z\n" : "x,y,z,f_n\n";
  std::size_t k = 0;
  for (int j = 0; j < r.grid.nv; ++j)
    for (int i = 0; i < r.grid.nu; ++i, ++k) {
      const Vec3 p = r.grid.point(i, j);
      const Vec3& f = r.smoothed[k];
      const double fn = f[0] * n[0] + f[1] * n[1] + f[2] * n[2];
      if (base)
        append_csv_row(text, {p[0], p[1], fn});
      else
        append_csv_row(text, {p[0], p[1], p[2], fn});
    }
  write_text_atomically(path, text);
}

void write_wall_vti(const std::string& path, const WallMap& ini, const WallMap& fin) {
  const Lattice L = lattice_of(fin.grid);
  const ImageLayout im = layout_of(L);
  const auto image = empty_image(L, im);
  const auto n = static_cast<vtkIdType>(L.size());
  const WallMap res = response(fin, ini);
  const Vec3 nrm = inward_normal(fin.wall);
  for (const auto& [map, stage] : {std::pair{&ini, "initial"}, std::pair{&fin, "final"}, std::pair{&res, "response"}}) {
    auto binned = new_array(std::string("force_binned_") + stage, 3, n);
    auto smooth = new_array(std::string("force_smoothed_") + stage, 3, n);
    auto normal = new_array(std::string("normal_smoothed_") + stage, 1, n);
    for (std::size_t k = 0; k < L.size(); ++k) {
      binned->SetTypedTuple(im.vtk_index[k], map->binned[k].data());
      smooth->SetTypedTuple(im.vtk_index[k], map->smoothed[k].data());
      const Vec3& f = map->smoothed[k];
      normal->SetValue(im.vtk_index[k], f[0] * nrm[0] + f[1] * nrm[1] + f[2] * nrm[2]);
    }
    image->GetPointData()->AddArray(binned);
    image->GetPointData()->AddArray(smooth);
    image->GetPointData()->AddArray(normal);
  }
  image->GetPointData()->SetActiveScalars("normal_smoothed_response");
  write_image(path, image);
}

void write_omega_sweep_csv(const std::string& path, const std::vector<SweepRow>& rows) {
  std::string text = "omega,peak,width,base_integral\n";
  for (const auto& r : rows)
    append_csv_row(text, {r.omega, r.peak, r.width, r.base_integral});
  write_text_atomically(path, text);
}

}  // namespace cvd::cg
