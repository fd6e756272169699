#pragma once
// Files of the coarse-graining stage (the only CG code that touches files).
// Every file is written under a temporary name and renamed into place.
//
//   <grid>.csv   x,y,z,s_xx,s_yy,s_zz,s_xy,s_xz,s_yz   the response (final - initial),
//                compression positive, mg/d^2
//   <grid>.vti   ParaView image data: stress_{initial,final,response} (symmetric
//                tensors in VTK's component order XX YY ZZ XY YZ XZ),
//                s_zz_response, antisymmetric_{initial,final,response} (yz, xz, xy),
//                density_* and kinetic_* when computed
//   base_force.csv  x,y,f_z (smoothed response, force per area on the packing)
//   <wall>_force.csv  x,y,z,f_n for the side walls; <wall>_force.vti with all maps
//   omega_sweep.csv  omega,peak,width,base_integral
#include <string>
#include <vector>

#include "dem/cg/coarse_grain.hpp"
#include "dem/cg/grid.hpp"
#include "dem/cg/wall_force.hpp"

namespace cvd::cg {

void write_field_csv(const std::string& path, const Grid& grid, const Fields& response);
void write_field_csv(const std::string& path, const std::vector<Vec3>& points, const Fields& response);
void write_field_vti(const std::string& path, const Lattice& lattice, const Fields& initial,
                     const Fields& final_state);

void write_wall_csv(const std::string& path, const WallMap& response);
void write_wall_vti(const std::string& path, const WallMap& initial, const WallMap& final_state);

struct SweepRow {
  double omega = 0;
  double peak = 0;           // maximum of the circular profile of the base sigma_zz response
  double width = 0;          // its full width at half maximum (0 when undefined)
  double base_integral = 0;  // integral of the base sigma_zz response over the base
};
void write_omega_sweep_csv(const std::string& path, const std::vector<SweepRow>& rows);

}  // namespace cvd::cg
