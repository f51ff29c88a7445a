#pragma once
// Helpers on SurfaceMesh used by the loader, the vehicle generator and the tests (additive to the
// surface_mesh.hpp contract; no assimp types).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "evtol/geometry/surface_mesh.hpp"

namespace evtol::geometry {

/// Merges vertices closer than `tolerance_m` (spatial hash); triangles are re-indexed.
void weld_vertices(SurfaceMesh& mesh, double tolerance_m);
/// Reverses every triangle (outward <-> inward).
void flip_orientation(SurfaceMesh& mesh);
/// Appends `from` to `to` (vertices and triangles; no welding).
void append(SurfaceMesh& to, const SurfaceMesh& from);
/// v <- rotation * (scale * v) + offset; a negative scale also flips the winding.
void transform(SurfaceMesh& mesh, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& offset_m,
               double scale = 1.0);
/// Roll, pitch, yaw applied in the aerospace z-y-x order: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy_rad);
/// Generalized winding number of a closed surface about p: ≈1 inside, ≈0 outside.
double winding_number(const SurfaceMesh& mesh, const Eigen::Vector3d& p);
/// True if a vertex of one closed surface lies inside the other, or (clearance_m > 0) if two
/// vertices of the two surfaces are closer than clearance_m. Used to check that separate body
/// parts neither cross nor touch (checked on vertices, so meshes should be reasonably fine).
bool surfaces_intersect_or_nest(const SurfaceMesh& a, const SurfaceMesh& b, double clearance_m);

}  // namespace evtol::geometry
