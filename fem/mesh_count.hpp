#pragma once
// The size of the box's coarse mesh, counted from the grading rule
// (fem/grading.hpp) and the sizes of a FemConfig as fem/box_problem.cpp
// applies them, without building the mesh: for the cost estimates and for
// fem.accuracy's choice of the element (fem/accuracy_choice.hpp). Both mesh
// sources (gmsh's box.geo and deal.II's generator) follow the rule, so the
// count is theirs; load refinements and adaptive cycles are not counted.
#include "fem/config.hpp"

namespace cvd::fem {

// Cells along x, y and z.
struct MeshCellCounts {
  double x = 0, y = 0, z = 0;
  double cells() const { return x * y * z; }
};

// The box lx x ly x height (height: the load point above the base) meshed
// with config's element_size, load_element_size, vertical_element_size and
// load_radius, before global refinements.
MeshCellCounts box_mesh_cells(const FemConfig& config, double lx, double ly, double height);

// Unknowns on those cells after config.global_refinements, as deal.II
// counts them (constrained boundary values included): three per node of
// Q_degree, i.e. 3 (p n_x + 1)(p n_y + 1)(p n_z + 1), and with `mixed` the
// Taylor-Hood Q2-Q1 pair, Q2 displacement and one Q1 pressure per vertex.
double box_mesh_unknowns(const MeshCellCounts& cells, int degree, bool mixed, int global_refinements);

}  // namespace cvd::fem
