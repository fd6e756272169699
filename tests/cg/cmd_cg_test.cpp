// `cvd cg DIR` end to end on a run directory holding constructed snapshots:
// the files of the run-directory contract, read back (the .vti with VTK's
// own reader), checked against the module's values and against statics;
// bad input refused with exit status 2.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkXMLImageDataReader.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/scene.hpp"
#include "dem/cg/cg_stage.hpp"
#include "dem/cg/samples.hpp"
#include "dem/snapshot_io.hpp"
#include "tests/cg/synthetic.hpp"
#include "tests/support/test_support.hpp"

namespace cvd::cg {
namespace {

namespace fs = std::filesystem;

int run(const std::string& args) {
  const int status = std::system((std::string(CVD_BINARY) + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}


const char* scene_text = R"(
[box]
n = 7
layers = 10
[cg]
spacing = 0.2
side_walls = true
layers = [1]
omega_sweep = [0.5, 1.0, 2.0]
)";

class CgCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("cvd_cg_cmd_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "dem");
    scene = app::parse_scene_string(scene_text, "test.toml");
    std::ofstream(dir / "scene.resolved.toml") << app::resolved_scene_toml(scene);
    // Columns in the 10.19 d box: unloaded, then 1 mg on the central column.
    initial = test::column_array(9, 9, 10, 0.0);
    final_state = test::column_array(9, 9, 10, 1.0);
    dem::write_snapshot((dir / "dem" / "initial.snap").string(), initial);
    dem::write_snapshot((dir / "dem" / "final.snap").string(), final_state);
  }
  void TearDown() override {
    if (!std::getenv("CVD_KEEP_TEST_DIRS")) fs::remove_all(dir);
  }
  fs::path dir;
  app::Scene scene;
  dem::Snapshot initial, final_state;
};

TEST_F(CgCommand, WritesTheRunDirectoryContract) {
  ASSERT_EQ(run("cg " + dir.string()), 0);
  for (const char* f : {"base.csv", "base.vti", "layer_1.csv", "side_xlo.csv", "side_yhi.vti", "slice_y0.csv",
                        "slice_y0.vti", "base_force.csv", "base_force.vti", "side_xlo_force.csv",
                        "omega_sweep.csv"})
    EXPECT_TRUE(fs::exists(dir / "cg" / f)) << f;
  for (const auto& e : fs::directory_iterator(dir / "cg"))
    EXPECT_NE(e.path().extension(), ".tmp") << "temporary left behind: " << e.path();

  // The CSV response equals the module's, point by point.
  std::string header;
  const auto rows = cvd::testing_support::read_numeric_csv(dir / "cg" / "base.csv", &header);
  EXPECT_EQ(header, "x,y,z,s_xx,s_yy,s_zz,s_xy,s_xz,s_yz");
  const StageResult r = run_stage(initial, final_state, scene.cg, scene.dem);
  const GridFields& base = r.grids.front();
  ASSERT_EQ(base.grid.name, "base");
  ASSERT_EQ(rows.size(), base.grid.size());
  const Fields res = response(base.final_state, base.initial);
  for (std::size_t k = 0; k < rows.size(); k += 97) {
    const Vec3 p = lattice_of(base.grid).point(k);
    EXPECT_NEAR(rows[k][0], p[0], 1e-9);
    EXPECT_NEAR(rows[k][1], p[1], 1e-9);
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(rows[k][3 + c], res.stress(k)[c], 1e-9 * (1 + std::abs(res.stress(k)[c])));
  }

  // The .vti read back by VTK's reader holds the same response.
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName((dir / "cg" / "base.vti").string().c_str());
  reader->Update();
  vtkImageData* im = reader->GetOutput();
  int dims[3];
  im->GetDimensions(dims);
  EXPECT_EQ(dims[0], base.grid.nu);
  EXPECT_EQ(dims[1], base.grid.nv);
  EXPECT_EQ(dims[2], 1);
  vtkDataArray* szz = im->GetPointData()->GetArray("s_zz_response");
  vtkDataArray* fin = im->GetPointData()->GetArray("stress_final");
  vtkDataArray* anti = im->GetPointData()->GetArray("antisymmetric_response");
  ASSERT_NE(szz, nullptr);
  ASSERT_NE(fin, nullptr);
  ASSERT_NE(anti, nullptr);
  EXPECT_EQ(fin->GetNumberOfComponents(), 6);
  double peak = 0;
  for (std::size_t k = 0; k < base.grid.size(); ++k) {
    EXPECT_NEAR(szz->GetTuple1(static_cast<vtkIdType>(k)), res.stress(k)[2], 1e-12);
    EXPECT_NEAR(fin->GetComponent(static_cast<vtkIdType>(k), 2), base.final_state.stress(k)[2], 1e-12);
    double x[3];
    im->GetPoint(static_cast<vtkIdType>(k), x);
    EXPECT_NEAR(x[0], rows[k][0], 1e-9);
    EXPECT_NEAR(x[1], rows[k][1], 1e-9);
    peak = std::max(peak, res.stress(k)[2]);
  }
  EXPECT_GT(peak, 0.1);  // the load shows

  // base_force.csv: x,y,f_z, integrating to the 1 mg added to the base.
  const auto bf = cvd::testing_support::read_numeric_csv(dir / "cg" / "base_force.csv", &header);
  EXPECT_EQ(header, "x,y,f_z");
  const Grid& g = r.walls.front().final_state.grid;
  ASSERT_EQ(bf.size(), g.size());
  double total = 0;
  for (int j = 0, k = 0; j < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i, ++k)
      total += bf[static_cast<std::size_t>(k)][2] * (i == 0 || i == g.nu - 1 ? 0.5 : 1.0) *
               (j == 0 || j == g.nv - 1 ? 0.5 : 1.0) * g.du[0] * g.dv[1];
  EXPECT_NEAR(total, 1.0, 1e-4);

  // omega_sweep.csv: one row per omega. The plane integral of sigma_zz at
  // z = 0 sees half of the kernel below the base, where nothing is: for the
  // loaded column (one continuous force path from the base to the top) it is
  // exactly F/2 = 0.5 at every omega, the other half being in base_force.
  const auto sw = cvd::testing_support::read_numeric_csv(dir / "cg" / "omega_sweep.csv", &header);
  EXPECT_EQ(header, "omega,peak,width,base_integral");
  ASSERT_EQ(sw.size(), 3u);
  EXPECT_DOUBLE_EQ(sw[1][0], 1.0);
  EXPECT_GT(sw[0][1], sw[2][1]);  // narrower kernel, higher peak
  for (const auto& row : sw) {
    EXPECT_GT(row[2], 0.0);
    // At omega = 2 the kernel (radius 6 d) reaches past the side walls of the
    // 10.19 d box, outside the integrated base: a few 1e-4 are lost.
    EXPECT_NEAR(row[3], 0.5, row[0] <= 1.0 ? 1e-4 : 1e-3) << "omega " << row[0];
  }
}

// Arbitrary points and a 3D box: the same numbers as the module at those points.
TEST_F(CgCommand, PointListsAndBoxes) {
  const std::vector<Vec3> pts = {{0, 0, 0}, {0.3, -1.2, 2.5}, {4.9, 4.9, 9.0}, {-2.0, 1.0, 5.5}};
  {
    std::ofstream f(dir / "pts.csv");
    f << "x,y,z\n";
    for (const auto& p : pts) f << p[0] << "," << p[1] << "," << p[2] << "\n";
  }
  ASSERT_EQ(run("cg " + dir.string() + " --points " + (dir / "pts.csv").string() + " --box -1,-1,1,1,1,3"), 0);
  const CgOptions opt = options_of(scene.cg);
  const Fields ref = response(coarse_grain(final_state, Samples::of(pts), opt), coarse_grain(initial, Samples::of(pts), opt));
  const auto rows = cvd::testing_support::read_numeric_csv(dir / "cg" / "points.csv");
  ASSERT_EQ(rows.size(), pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k)
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(rows[k][3 + c], ref.stress(k)[c], 1e-9 * (1 + std::abs(ref.stress(k)[c])));
  EXPECT_GT(ref.stress(1)[2], 0.0);
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName((dir / "cg" / "box.vti").string().c_str());
  reader->Update();
  int dims[3];
  reader->GetOutput()->GetDimensions(dims);
  EXPECT_EQ(dims[0], 11);  // 2 d at 0.2 d
  EXPECT_EQ(dims[1], 11);
  EXPECT_EQ(dims[2], 11);
  EXPECT_EQ(cvd::testing_support::read_numeric_csv(dir / "cg" / "box.csv").size(), 1331u);
  // A malformed point list is bad input.
  std::ofstream(dir / "bad.csv") << "x,y,z\n1,2\n";
  EXPECT_EQ(run("cg " + dir.string() + " --points " + (dir / "bad.csv").string()), 2);
}

TEST_F(CgCommand, RefusesBadInputWithStatus2) {
  EXPECT_EQ(run("cg " + (dir / "nowhere").string()), 2);
  {  // a truncated snapshot
    std::ofstream(dir / "dem" / "final.snap", std::ios::trunc) << "not a snapshot";
  }
  EXPECT_EQ(run("cg " + dir.string()), 2);
  EXPECT_FALSE(fs::exists(dir / "cg" / "base.csv"));
  fs::remove(dir / "scene.resolved.toml");
  EXPECT_EQ(run("cg " + dir.string()), 2);
}

}  // namespace
}  // namespace cvd::cg
