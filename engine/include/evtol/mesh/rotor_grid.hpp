#pragma once
// Grids of an isolated rotor in hover (Caradonna-Tung validation, `evtolsim characterize`): one
// domain, a cylindrical far field about the rotor axis minus the blades, in the rotor frame (hub
// at the origin, axis +z). The whole domain turns with the blades, so the problem is steady in
// this frame (evtol/flow/rotating_frame.hpp) and there is no sliding interface. Made by the same
// mesher as the vehicle grids (evtolsim-mesh, job kind "isolated_rotor"), with the same checks
// (inverted, degenerate and sliver cells; docs/grids.md).
//
// Sizes scale with the blade's reference chord c: the blade-surface spacing h_blade sets the
// level, and every other spacing is a fixed multiple of it, so the levels are geometrically
// similar (a requirement of Richardson extrapolation): the leading and trailing edges and the
// tip h_blade/2, the rotor-disk region 10 h_blade, the wake below it 16 h_blade, the far field
// 60 h_blade; growth 1.25 away from every wall.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "evtol/geometry/surface_mesh.hpp"
#include "evtol/mesh/tet_mesh.hpp"

namespace evtol::mesh {

/// The isolated-rotor levels, by blade-surface spacing: ci c/17, coarse c/25, medium c/35,
/// fine c/50.
const std::vector<std::string>& isolated_rotor_levels();
/// c / h_blade of a level; throws ConfigError naming --level for an unknown one.
double isolated_rotor_chords_per_spacing(const std::string& level);

struct IsolatedRotorSizing {
  std::string level = "coarse";
  double h_blade_m = 0.0;  ///< blade-surface spacing
  double h_edge_m = 0.0;   ///< at the leading/trailing edges and the tip (curved or sharp edges)
  double h_disk_m = 0.0;   ///< the rotor-disk region (1.15 R, from 0.25 R below to 0.1 R above)
  double h_wake_m = 0.0;   ///< the wake region below it (1.0 R, down to 1.5 R below the hub)
  double h_far_m = 0.0;    ///< largest spacing
  double growth = 1.25;
  double farfield_radius_m = 0.0;  ///< 4 R
  double farfield_above_m = 0.0;   ///< 3 R above the hub
  double farfield_below_m = 0.0;   ///< 5 R below the hub (the wake leaves through it)
  double classify_angle_deg = 40.0;
  double min_dihedral_deg = 3.0;
  /// Cells still below min_dihedral_deg after the mesher's sliver removal: "warn" (accepted and
  /// listed in the report; the default here: HXT leaves a few flat cells in the thin wedge of a
  /// sharp trailing edge, all of whose nodes lie on the blade, which the removal may not touch)
  /// or "error". Inverted and degenerate cells are always refused.
  std::string below_min_dihedral = "warn";
  int threads = 1;
  [[nodiscard]] std::string canonical() const;
};

/// The preset of `level` for a rotor of radius R and reference chord c (both > 0).
IsolatedRotorSizing isolated_rotor_sizing(const std::string& level, double radius_m,
                                          double chord_m);

/// Points every `spacing` m along the edges of a closed blade surface where it turns sharply:
/// adjacent triangles whose normals differ by an angle theta with theta / d > 1 / (2 h_blade)
/// (d: the distance of their centroids) -- the trailing edge, the tip and root caps' rims and
/// the leading edge of an aerofoil whose nose radius is below ~h_blade.
std::vector<Eigen::Vector3d> blade_edge_points(const geometry::SurfaceMesh& blade, double h_blade_m,
                                               double spacing_m);

struct IsolatedRotorGrid {
  TetMesh mesh;
  std::filesystem::path dir;  ///< grid.msh, mesh_report.json, mesher/
  std::string hash;           ///< of the blades, the sizing and the grid format
  bool reused = false;
  std::string report_json;
  double mesh_wall_s = 0.0;
};

/// Makes (or reuses: same hash in dir/mesh_report.json) the grid of an isolated rotor whose
/// closed blade surfaces are given in the rotor frame. The wall boundary is wall_<name>, the far
/// field `farfield` (the cylinder's side and top) and `farfield_outflow` (its bottom end, below
/// the rotor: the wake leaves through it), the domain domain_<name>. Throws ConfigError for a blade
/// that is not closed or reaches outside the disk region, RuntimeError if meshing fails or the grid
/// has inverted, degenerate or sliver cells.
IsolatedRotorGrid isolated_rotor_grid(const std::vector<geometry::SurfaceMesh>& blades_rotor_frame,
                                      double radius_m, const IsolatedRotorSizing& sizing,
                                      const std::filesystem::path& dir,
                                      const std::string& name = "rotor");

}  // namespace evtol::mesh
