// The FEM box of a cvd scene (docs/model.md §7), all hexahedra: a structured
// extrusion (Layers + Recombine, i.e. transfinite) graded toward the load
// axis x = y = 0 and toward the loaded top, so that p4est can take it as its
// coarse mesh. Run by `cvd fem` (fem/gmsh_mesh.cpp) as
//   gmsh -3 -format msh22 -setnumber Lx .. -setnumber H .. box.geo -o box.msh
//
// Grading rule (the same as fem/grading.cpp, keep them in step): from the
// axis (or from the top, downward) a uniform fine zone of half-width
// fine_zone with elements h_load, then elements growing by `grading` up to
// h_far, then uniform h_far to the wall; the last element takes what is left
// (0.5 to 1.5 elements). Vertically the cap is Min(h_far, H/12).
//
// Physical surfaces = fem::BoundaryId: 1 base (z = 0), 2 xlo, 3 xhi, 4 ylo,
// 5 yhi, 6 top (z = H). Physical volume 1 = the solid.

DefineConstant[
  Lx = {10.19, Name "box side along x [d]"},
  Ly = {10.19, Name "box side along y [d]"},
  H = {9.69, Name "height: the DEM load point above the base [d]"},
  h_load = {0.25, Name "element size at the load axis and under the top [d]"},
  h_far = {1.0, Name "element size far from the load [d]"},
  fine_zone = {0.75, Name "half-width of the uniform fine zone [d], about 1.5 load radii"},
  grading = {1.3, Name "growth ratio from h_load to h_far"},
  h_vertical = {0, Name "largest element thickness through the height [d]; 0 = Min(h_far, H/12)"}
];

// steps[] from 0 to len by the grading rule (inputs len, st_w).
Macro HalfSteps
  steps[] = {};
  pos = 0; h = h_load; done = 0; tol = 1e-9 * len;
  For k In {1:20000}
    If (done == 0)
      If (pos < st_w - tol)
        step = h_load;
      Else
        step = Min(h * grading, h_far);
        h = step;
      EndIf
      If (len - pos < 1.5 * step)
        step = len - pos;
      EndIf
      steps[] += step;
      pos += step;
      If (pos >= len - tol)
        done = 1;
      EndIf
    EndIf
  EndFor
Return

// Layers of a whole side of length `side`, mirrored about the axis: ones[]
// (one element per layer) and cum[] (cumulative heights over side).
Macro SideLayers
  len = side / 2; st_w = fine_zone;
  Call HalfSteps;
  n = #steps[];
  sizes[] = {};
  For k In {0:n-1}
    sizes[] += steps[n - 1 - k];
  EndFor
  For k In {0:n-1}
    sizes[] += steps[k];
  EndFor
  ones[] = {}; cum[] = {}; acc = 0;
  For k In {0:#sizes[]-1}
    acc += sizes[k];
    ones[] += 1;
    cum[] += acc / side;
  EndFor
  cum[#cum[]-1] = 1;
Return

// (a Call must stand on its own line: gmsh resumes after the line.)
side = Lx;
Call SideLayers;
ox[] = ones[];
cx[] = cum[];
side = Ly;
Call SideLayers;
oy[] = ones[];
cy[] = cum[];

// Vertical: finest under the top, from the base upward; elements no
// thicker than H/12 (fem::vertical_element_size), so the base where the
// stress is measured has at least twelve layers above it.
len = H; st_w = fine_zone;
h_lateral = h_far;
If (h_vertical > 0)
  h_far = h_vertical;
Else
  h_far = Min(h_far, H / 12);
EndIf
Call HalfSteps;
h_far = h_lateral;
n = #steps[];
oz[] = {}; cz[] = {}; acc = 0;
For k In {0:n-1}
  acc += steps[n - 1 - k];
  oz[] += 1;
  cz[] += acc / H;
EndFor
cz[n-1] = 1;

Point(1) = {-Lx/2, -Ly/2, 0};
ex[] = Extrude {Lx, 0, 0} { Point{1}; Layers{ox[], cx[]}; };
ey[] = Extrude {0, Ly, 0} { Line{ex[1]}; Layers{oy[], cy[]}; Recombine; };
ez[] = Extrude {0, 0, H} { Surface{ey[1]}; Layers{oz[], cz[]}; Recombine; };

e = 1e-6 * (Lx + Ly + H);
base[] = Surface In BoundingBox{-Lx/2-e, -Ly/2-e, -e, Lx/2+e, Ly/2+e, e};
top[] = Surface In BoundingBox{-Lx/2-e, -Ly/2-e, H-e, Lx/2+e, Ly/2+e, H+e};
xlo[] = Surface In BoundingBox{-Lx/2-e, -Ly/2-e, -e, -Lx/2+e, Ly/2+e, H+e};
xhi[] = Surface In BoundingBox{Lx/2-e, -Ly/2-e, -e, Lx/2+e, Ly/2+e, H+e};
ylo[] = Surface In BoundingBox{-Lx/2-e, -Ly/2-e, -e, Lx/2+e, -Ly/2+e, H+e};
yhi[] = Surface In BoundingBox{-Lx/2-e, Ly/2-e, -e, Lx/2+e, Ly/2+e, H+e};

Physical Surface("base", 1) = base[];
Physical Surface("xlo", 2) = xlo[];
Physical Surface("xhi", 3) = xhi[];
Physical Surface("ylo", 4) = ylo[];
Physical Surface("yhi", 5) = yhi[];
Physical Surface("top", 6) = top[];
Physical Volume("solid", 1) = {ez[1]};
