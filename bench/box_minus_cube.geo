// PEER-OPENFOAM.md geometry: box [0,4]x[0,2]x[0,2] minus the cube [0.8,1.2]^3, uniform size h.
// gmsh -3 -format msh22 -setnumber h 0.0666667 box_minus_cube.geo -o mesh.msh
SetFactory("OpenCASCADE");
If (!Exists(h)) h = 4/60; EndIf
Box(1) = {0, 0, 0, 4, 2, 2};
Box(2) = {0.8, 0.8, 0.8, 0.4, 0.4, 0.4};
BooleanDifference(3) = { Volume{1}; Delete; }{ Volume{2}; Delete; };
eps = 1e-6;
inl() = Surface In BoundingBox{-eps, -eps, -eps, eps, 2+eps, 2+eps};
outl() = Surface In BoundingBox{4-eps, -eps, -eps, 4+eps, 2+eps, 2+eps};
obs() = Surface In BoundingBox{0.8-eps, 0.8-eps, 0.8-eps, 1.2+eps, 1.2+eps, 1.2+eps};
all() = Boundary{ Volume{3}; };
Physical Surface("inlet") = inl();
Physical Surface("outlet") = outl();
Physical Surface("obstacle") = obs();
Physical Surface("sides") = all();
Physical Surface("sides") -= {inl(), outl(), obs()};
Physical Volume("fluid") = {3};
Mesh.MeshSizeMin = h;
Mesh.MeshSizeMax = h;
Mesh.Algorithm3D = 1;
