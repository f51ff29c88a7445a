// Unit-diameter sphere (radius 0.5) in a cube [-5,5]^3, for the subsonic-sphere validation.
// Generate (Gmsh 4.8): gmsh -3 -format msh41 -setnumber hs 0.1 sphere.geo -o sphere_h0.1.msh
// Committed: hs = 0.1, 0.072, 0.05 (validation) and 0.12 (unit tests). hs = 0.07 was skipped: it
// has a sliver tet with two faces on the sphere (volume 3.7e-6), the residual's hot spot there.
SetFactory("OpenCASCADE");
If (!Exists(hs)) hs = 0.1; EndIf
hf = 1.2;
Box(1) = {-5, -5, -5, 10, 10, 10};
Sphere(2) = {0, 0, 0, 0.5};
BooleanDifference(3) = { Volume{1}; Delete; }{ Volume{2}; Delete; };
s() = Boundary{ Volume{3}; };
sph() = Surface In BoundingBox{-0.6, -0.6, -0.6, 0.6, 0.6, 0.6};
Physical Surface("wall_sphere") = sph();
Physical Surface("farfield") = s();
Physical Surface("farfield") -= sph();
Physical Volume("domain") = {3};
Field[1] = Distance; Field[1].SurfacesList = {sph()}; Field[1].Sampling = 100;
Field[2] = MathEval; Field[2].F = Sprintf("%g + 0.25*F1", hs);
Field[3] = Min; Field[3].FieldsList = {2};
Background Field = 3;
Mesh.MeshSizeMax = hf;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
Mesh.Algorithm3D = 1;
