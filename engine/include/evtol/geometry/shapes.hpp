#pragma once
// Parametric closed surfaces for the vehicle generator (tools/vehicle_gen): aerofoil blades and
// simple body primitives. Everything is outward-oriented and watertight by construction.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "evtol/geometry/surface_mesh.hpp"

namespace evtol::geometry {

/// NACA 4-digit section "MPTT" (e.g. "0012", "4412"), closed trailing edge.
struct Naca4 {
  double max_camber = 0.0;      ///< m, fraction of chord
  double camber_pos = 0.0;      ///< p, fraction of chord
  double thickness = 0.12;      ///< t, fraction of chord
  /// Parses "0012" / "NACA 4412" / "naca2412"; throws ConfigError-free std::invalid_argument.
  static Naca4 parse(const std::string& designation);
  /// Half-thickness y_t(x) with the closed-trailing-edge coefficient (−0.1036).
  [[nodiscard]] double half_thickness(double x) const;
  [[nodiscard]] double camber(double x) const;
  [[nodiscard]] double camber_slope(double x) const;
  /// Upper (upper=true) or lower surface point at chord fraction x, in chord units.
  [[nodiscard]] Eigen::Vector2d surface(double x, bool upper) const;
  /// Zero-lift angle from thin-aerofoil theory (rad, negative for positive camber).
  [[nodiscard]] double zero_lift_angle_rad() const;
};

/// One rotor's blades, in the rotor frame: hub at the origin, rotor axis +z.
struct BladeSpec {
  double radius_m = 0.65;
  int blade_count = 2;
  double root_cutout = 0.2;      ///< r/R where the blade starts
  double chord_root_m = 0.15;    ///< chord at the root cut-out
  double chord_tip_m = 0.10;     ///< chord at the tip (linear taper in between)
  double pitch_75_rad = 0.2;     ///< geometric pitch of the chord line at r = 0.75 R
  double twist_rad = -0.2;       ///< linear: pitch(tip) − pitch(root-to-tip linear), per R
  bool ideal_twist = false;      ///< pitch = pitch_75 · 0.75 / (r/R) instead of linear
  double pitch_axis = 0.25;      ///< chord fraction of the pitch (feathering) axis
  Naca4 section;
  int spin_direction = 1;        ///< +1: ω along +z (ccw seen from +z), −1: cw (mirrored blades)
  int stations = 12;             ///< spanwise sections (cosine-clustered at root and tip)
  int chord_points = 16;         ///< points per surface side (cosine-clustered)
  [[nodiscard]] double chord_m(double r_over_R) const;
  [[nodiscard]] double pitch_rad(double r_over_R) const;
};

/// The blade surfaces, one closed part per blade ("blade_1".."blade_N"). The leading edge faces
/// the direction of rotation; positive pitch raises the leading edge towards +z.
std::vector<SurfaceMesh> make_blades(const BladeSpec& spec);

/// Superellipsoid |x/a|^n + |y/b|^n + |z/c|^n = 1 (n = 2: ellipsoid), centred at `center_m`.
SurfaceMesh make_superellipsoid(const std::string& name, const Eigen::Vector3d& center_m,
                                const Eigen::Vector3d& semi_axes_m, double exponent, int n_azimuth,
                                int n_polar);
/// Implicit value of the superellipsoid (< 1 inside).
double superellipsoid_value(const Eigen::Vector3d& p, const Eigen::Vector3d& center_m,
                            const Eigen::Vector3d& semi_axes_m, double exponent);

/// Capsule (cylinder with hemispherical ends) from p0 to p1 (the centres of the end spheres);
/// the cylinder is split into n_length segments.
SurfaceMesh make_capsule(const std::string& name, const Eigen::Vector3d& p0_m,
                         const Eigen::Vector3d& p1_m, double radius_m, int n_around,
                         int n_cap_rings, int n_length = 1);

}  // namespace evtol::geometry
