// Two volumes sharing an interface, with the mesher's naming convention, for the .msh reader tests.
// gmsh -3 -format msh41 two_zone_cube.geo -o two_zone_cube_41.msh   (add -bin for binary, -format msh22 for 2.2)
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Box(2) = {1, 0, 0, 1, 1, 1};
BooleanFragments{ Volume{1, 2}; Delete; }{}
Physical Volume("domain_body") = {1};
Physical Volume("domain_rotor_3") = {2};
iface() = Surface In BoundingBox{0.99, -0.01, -0.01, 1.01, 1.01, 1.01};
all() = Boundary{ Volume{1, 2}; };
Physical Surface("sliding_rotor_3_inner") = iface();
Physical Surface("farfield") = all();
Physical Surface("farfield") -= iface();
Mesh.MeshSizeMax = 0.5;
