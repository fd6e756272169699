#include "dem/dem_output.hpp"
#include "common/atomic_file.hpp"
#include "dem/vtk_xml_file.hpp"

#include <fmt/format.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataWriter.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace cvd::dem {

namespace {

vtkNew<vtkDoubleArray> vectors(const char* name, vtkIdType n) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(n);
  return a;
}

}  // namespace

void write_particles_vtp(const std::string& path, const Snapshot& s, const Snapshot& reference) {
  const auto n = static_cast<vtkIdType>(s.size());
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(n);
  vtkNew<vtkCellArray> verts;
  vtkNew<vtkDoubleArray> radius;
  radius->SetName("radius");
  radius->SetNumberOfTuples(n);
  auto vel = vectors("velocity", n), disp = vectors("displacement", n), force = vectors("force", n),
       torque = vectors("torque", n), omega = vectors("angular_velocity", n);
  for (vtkIdType i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    pts->SetPoint(i, s.position[k].data());
    verts->InsertNextCell(1, &i);
    radius->SetValue(i, s.radius[k]);
    vel->SetTuple(i, s.velocity[k].data());
    const Vec3 u = {s.position[k][0] - reference.position[k][0],
                    s.position[k][1] - reference.position[k][1],
                    s.position[k][2] - reference.position[k][2]};
    disp->SetTuple(i, u.data());
    force->SetTuple(i, s.force[k].data());
    torque->SetTuple(i, s.torque[k].data());
    omega->SetTuple(i, s.omega[k].data());
  }
  vtkNew<vtkPolyData> pd;
  pd->SetPoints(pts);
  pd->SetVerts(verts);
  pd->GetPointData()->AddArray(radius);
  pd->GetPointData()->SetScalars(radius);
  pd->GetPointData()->AddArray(vel);
  pd->GetPointData()->AddArray(disp);
  pd->GetPointData()->AddArray(force);
  pd->GetPointData()->AddArray(torque);
  pd->GetPointData()->AddArray(omega);
  vtkNew<vtkXMLPolyDataWriter> writer;
  write_vtk_xml(*writer, pd, path);
}

void write_contacts_vtp(const std::string& path, const Snapshot& s) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  for (const auto& x : s.position) pts->InsertNextPoint(x.data());
  vtkNew<vtkCellArray> lines;
  const auto nc = static_cast<vtkIdType>(s.contacts.size() + s.wall_contacts.size());
  auto force = vectors("force", nc);
  vtkNew<vtkDoubleArray> magnitude, normal;
  magnitude->SetName("force_magnitude");
  magnitude->SetNumberOfTuples(nc);
  normal->SetName("normal_force");
  normal->SetNumberOfTuples(nc);
  vtkNew<vtkIntArray> sliding, kind;
  sliding->SetName("sliding");
  sliding->SetNumberOfTuples(nc);
  kind->SetName("kind");
  kind->SetNumberOfTuples(nc);
  vtkIdType cell = 0;
  auto add = [&](vtkIdType a, vtkIdType b, const Vec3& f, const Vec3& branch, bool slide, int k) {
    const vtkIdType ids[2] = {a, b};
    lines->InsertNextCell(2, ids);
    force->SetTuple(cell, f.data());
    magnitude->SetValue(cell, std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
    const double bl = std::sqrt(branch[0] * branch[0] + branch[1] * branch[1] + branch[2] * branch[2]);
    normal->SetValue(cell, bl > 0 ? (f[0] * branch[0] + f[1] * branch[1] + f[2] * branch[2]) / bl : 0);
    sliding->SetValue(cell, slide ? 1 : 0);
    kind->SetValue(cell, k);
    ++cell;
  };
  for (const auto& c : s.contacts) add(c.i, c.j, c.force, c.branch, c.sliding, 0);
  for (const auto& c : s.wall_contacts) {
    const vtkIdType p = pts->InsertNextPoint(c.point.data());
    add(c.i, p, c.force, c.branch, c.sliding, 1 + c.wall);
  }
  vtkNew<vtkPolyData> pd;
  pd->SetPoints(pts);
  pd->SetLines(lines);
  pd->GetCellData()->AddArray(force);
  pd->GetCellData()->AddArray(magnitude);
  pd->GetCellData()->SetScalars(magnitude);
  pd->GetCellData()->AddArray(normal);
  pd->GetCellData()->AddArray(sliding);
  pd->GetCellData()->AddArray(kind);
  vtkNew<vtkXMLPolyDataWriter> writer;
  write_vtk_xml(*writer, pd, path);
}

void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& files) {
  std::string text = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& [t, name] : files)
    text += fmt::format("    <DataSet timestep=\"{:.17g}\" part=\"0\" file=\"{}\"/>\n", t, name);
  text += "  </Collection>\n</VTKFile>\n";
  write_text_atomically(path, text);
}

std::array<Vec3, wall_count> wall_forces(const Snapshot& s) {
  std::array<Vec3, wall_count> f{};
  for (const auto& c : s.wall_contacts)
    for (int k = 0; k < 3; ++k) f[c.wall][k] -= c.force[k];
  return f;
}

std::string to_json(const DemSummary& s) {
  using nlohmann::json;
  auto stage = [](const StageNumbers& n) {
    return json{{"steps", n.steps}, {"end_step", n.end_step},
                {"ke_per_particle", n.ke_per_particle}, {"max_force", n.max_force}};
  };
  json walls = json::object();
  for (int w = 0; w < wall_count; ++w)
    walls[wall_names[w]] = {{"initial", s.wall_force_initial[w]}, {"final", s.wall_force_final[w]}};
  json j = {
      {"scene_hash", s.scene_hash},
      {"particles", s.particles},
      {"threads", s.threads},
      {"thread_choice", {{"by_speed", s.threads_by_speed},
                         {"steps_on_1", s.steps_on_one_thread},
                         {"steps_on_" + std::to_string(s.threads), s.steps_on_all_threads}}},
      {"dt", s.dt},
      {"steps", s.relax.end_step},
      {"settle", stage(s.settle)},
      {"relax", stage(s.relax)},
      {"wall_time_s", s.wall_seconds},
      {"settle_time_s", s.settle_seconds},
      {"response_time_s", s.response_seconds},
      {"final_ke_per_particle", s.final_ke_per_particle},
      {"max_residual_force", s.max_residual_force},
      {"wall_forces", walls},
      {"wall_forces_note", "force each wall receives from the particles [mg]"},
      {"load", {{"force", s.load}, {"particles", s.loaded}, {"ramp_steps", s.ramp_steps}}},
      {"contacts_final", {{"pairs", s.pair_contacts_final}, {"walls", s.wall_contacts_final}}},
      {"resumed_from_checkpoint", s.resumed},
      {"route", s.route},
      {"reference", "LAMMPS 29 Sep 2021 pair gran/hooke/history, fix wall/gran, fix nve/sphere"}};
  if (s.route == "linear")
    j["linear_response"] = {{"unknowns", s.linear_unknowns},
                            {"relative_residual", s.linear_residual},
                            {"solve_s", s.linear_seconds},
                            {"active_set", {{"solves", s.linear_rounds},
                                            {"converged", s.linear_set_converged},
                                            {"opened", s.linear_opened},
                                            {"slid", s.linear_slid},
                                            {"closed", s.linear_closed},
                                            {"frozen", s.linear_frozen},
                                            {"near_contacts", s.linear_near},
                                            {"increments", s.linear_increments},
                                            {"factorisations", s.linear_factorisations}}},
                            {"note", "relax stage replaced by linear solves of the settled contact network (active set: contacts that open or slide); final = settled + response"}};
  if (!s.settled_from.empty()) j["settled_from"] = s.settled_from;
  if (!s.route_reason.empty()) j["route_reason"] = s.route_reason;
  for (const auto& r : s.route_stages)
    j["route_stages"].push_back({{"stage", r.stage}, {"method", r.method}, {"reason", r.reason},
                                 {"fell_back_to_dynamics", r.fell_back}, {"fall_steps", r.fall_steps},
                                 {"iterations", r.iterations}, {"factorisations", r.factorisations}, {"static_max_force", r.max_force},
                                 {"rounds", r.rounds}, {"hold_steps", r.hold_steps}, {"hold_drift", r.hold_drift},
                                 {"seconds", r.seconds}});
  return j.dump(2);
}

void write_summary_json(const std::string& path, const DemSummary& s) { write_text_atomically(path, to_json(s) + "\n"); }

}  // namespace cvd::dem
