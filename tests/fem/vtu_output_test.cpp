// The .pvtu/.vtu output read back with VTK: the stress is one 3 x 3 tensor
// array "stress" (nine components, symmetric), next to the von Mises scalar
// and the displacement vector. On an affine displacement field (strain plus
// rotation, imposed on the supports, exact traction on the top) every
// output point must carry the uniform compression-positive stress
// -C : sym(G), von Mises of that tensor, and u = G x, to the float32
// precision deal.II writes (3e-7 relative).
#include <gtest/gtest.h>

#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPUnstructuredGridReader.h>

#include <cmath>
#include <filesystem>

#include "fem/elastic_box.hpp"

namespace cvd::fem {
namespace {

const double G[3][3] = {{1.0e-3, 0.4e-3, -0.2e-3}, {-0.1e-3, -0.5e-3, 0.3e-3}, {0.25e-3, 0.6e-3, 0.8e-3}};

TEST(VtuOutput, StressTensorReadsBackWithVtk) {
  const Voigt v = cubic_voigt({3.0, 1.2, 0.4});
  const Tensor4 C = tensor_from_voigt(v);
  double s[3][3] = {};  // tension positive
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) s[i][j] += C[i][j][k][l] * 0.5 * (G[k][l] + G[l][k]);
  ElasticProblem p;
  p.box = {3.0, 2.2, 1.7};
  p.stiffness = v;
  p.degree = 2;
  for (const unsigned id : support_boundaries) p.faces[id] = FaceCondition::prescribed;
  p.prescribed_displacement = [](const Vec3& x) {
    Vec3 u{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) u[i] += G[i][j] * x[j];
    return u;
  };
  p.top_traction = [s](const Vec3&) { return Vec3{s[0][2], s[1][2], s[2][2]}; };
  p.mesh.source = MeshSource::dealii;
  p.mesh.element_size = 0.8;
  p.mesh.load_element_size = 0.4;
  p.mesh.fine_zone_radius = 0.4;
  p.solver.kind = Solver::cg_amg;
  p.solver.tolerance = 1e-13;
  ElasticBox box(p);
  box.run();
  const std::string dir = ::testing::TempDir() + "/vtu_output";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(box.write_vtu(dir, "solution"), "solution.pvtu");

  auto reader = vtkSmartPointer<vtkXMLPUnstructuredGridReader>::New();
  reader->SetFileName((dir + "/solution.pvtu").c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  ASSERT_NE(grid, nullptr);
  ASSERT_GT(grid->GetNumberOfPoints(), 100);
  vtkDataArray* stress = grid->GetPointData()->GetArray("stress");
  vtkDataArray* mises = grid->GetPointData()->GetArray("von_mises");
  vtkDataArray* u = grid->GetPointData()->GetArray("displacement");
  ASSERT_NE(stress, nullptr);
  ASSERT_NE(mises, nullptr);
  ASSERT_NE(u, nullptr);
  EXPECT_EQ(stress->GetNumberOfComponents(), 9);
  EXPECT_EQ(mises->GetNumberOfComponents(), 1);
  EXPECT_EQ(u->GetNumberOfComponents(), 3);
  EXPECT_EQ(grid->GetPointData()->GetArray("s_xx"), nullptr);  // no loose scalars any more

  // Expected: compression positive, and its von Mises.
  double e[3][3], tr = 0, scale = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      e[i][j] = -s[i][j];
      scale = std::max(scale, std::abs(e[i][j]));
    }
  for (int i = 0; i < 3; ++i) tr += e[i][i];
  double dd = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double d = e[i][j] - (i == j ? tr / 3 : 0.0);
      dd += d * d;
    }
  const double vm = std::sqrt(1.5 * dd);
  ASSERT_GT(vm, 1e-2 * scale);
  for (vtkIdType k = 0; k < grid->GetNumberOfPoints(); ++k) {
    double x[3], t[9], uk[3];
    grid->GetPoint(k, x);
    stress->GetTuple(k, t);
    u->GetTuple(k, uk);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) ASSERT_NEAR(t[3 * i + j], e[i][j], 3e-7 * scale) << "point " << k << " " << i << j;
    ASSERT_NEAR(mises->GetTuple1(k), vm, 3e-7 * scale);
    for (int i = 0; i < 3; ++i) {
      double ex = 0;
      for (int j = 0; j < 3; ++j) ex += G[i][j] * x[j];
      ASSERT_NEAR(uk[i], ex, 3e-7 * 5e-3);  // |u| < 5e-3 here
    }
  }
}

}  // namespace
}  // namespace cvd::fem
