#pragma once
// Isolated-rotor hover by CFD: the Euler solver on an isolated-rotor grid
// (evtol/mesh/rotor_grid.hpp) in the frame turning with the blades (evtol/flow/rotating_frame.hpp),
// marched to a steady state with local time stepping (SSP-RK3, per-cell dt). Gives thrust,
// torque, C_T, C_Q and the figure of merit, and chordwise pressure coefficients at radial
// stations (Caradonna-Tung validation, `evtolsim characterize`).
//
// Frames and units: SI; the rotor frame (hub at the origin, axis +z, the blades turn about
// spin * z, thrust along +z). Coefficients: C_T = T / (rho pi R^2 (Omega R)^2),
// C_Q = Q / (rho pi R^3 (Omega R)^2), FM = C_T^1.5 / (sqrt(2) C_Q) [Leishman, Principles of
// Helicopter Aerodynamics, 2nd ed., Eqs. (2.14), (2.19), (2.45)]; Cp = (p - p_inf) /
// (rho_inf (Omega r)^2 / 2) at station r.
#include <functional>
#include <string>
#include <vector>

#include "evtol/flow/solver.hpp"
#include "evtol/mesh/tet_mesh.hpp"

namespace evtol::aero {

struct HoverCfdOptions {
  double omega_rad_s = 0.0;  ///< rotor speed (> 0)
  int spin = 1;              ///< +1: the blades turn about +z, -1: about -z (thrust along +z)
  double radius_m = 0.0;     ///< rotor radius R (> 0)
  double air_density_kg_m3 = 1.225;
  double air_pressure_Pa = 101325.0;
  std::string wall = "wall_rotor";  ///< the blades' boundary; every other one is the far field
  /// The far field's kind, both in still air: pressure_farfield (static pressure out, total
  /// pressure in: the jet leaves and the entrainment enters freely) or farfield (Riemann
  /// invariants of still air: its impedance p' = rho c u' holds the jet back and the wake
  /// recirculates, so C_T falls without end; kept for comparison,
  /// docs/validation/caradonna-tung.md).
  flow::BcType farfield = flow::BcType::pressure_farfield;
  /// The kind of the far field's bottom end `farfield_outflow` (mesh/rotor_grid.hpp), through
  /// which the wake leaves; `farfield` then holds for the side and top only. A grid without that
  /// boundary gives every far-field face `farfield`.
  flow::BcType outflow = flow::BcType::pressure_farfield;
  /// Local time steps capped at this multiple of the smallest (0: no cap; TimeOptions).
  double local_dt_max_ratio = 0.0;
  /// The flow scheme: the default, with Venkatakrishnan's threshold capped at half the local
  /// range, which the trailing-edge cells of blade grids need (docs/flow-solver.md "Range cap").
  flow::SchemeOptions scheme = [] {
    flow::SchemeOptions s;
    s.venkat_range = 0.5;
    return s;
  }();
  double cfl = 1.0;       ///< SSP-RK3 with per-cell dt
  int iterations = 2000;  ///< pseudo-time iterations (the run stops here)
  /// Stop earlier when C_T changed by less than this (relative) over the last `window`
  /// iterations and at least min_iterations ran (0: never earlier).
  double ct_tolerance = 0.0;
  int window = 200;
  int min_iterations = 0;
  /// The run starts from still air plus the momentum-theory inflow of a rotor with this C_T
  /// (0: still air): inside r < R the axial velocity of an actuator disk on its axis,
  /// -v_h (1 - z / sqrt(z^2 + R^2)), v_h = Omega R sqrt(C_T / 2) [Leishman, Eq. (2.15)]; it only
  /// shortens the transient (the steady state does not depend on it).
  double initial_inflow_ct = 0.0;
  double max_wall_s = 0.0;  ///< > 0: also stop after this many seconds (the result says so)
  int report_every = 10;    ///< history sample interval (iterations)
  int threads = 0;          ///< OpenMP threads (0: leave as is)
};

struct HoverLoads {
  double thrust_N = 0.0;    ///< along +z
  double torque_N_m = 0.0;  ///< about +z, opposing the rotation (> 0 for a driven rotor)
  double ct = 0.0, cq = 0.0, fm = 0.0;
};

struct HoverSample {
  int iteration = 0;
  double density_residual = 0.0;  ///< L2 of d(rho)/dt
  HoverLoads loads;
  double wall_s = 0.0;
};

struct HoverCfdResult {
  HoverLoads loads;  ///< at the end
  std::vector<HoverSample> history;
  int iterations = 0;
  bool converged = false;    ///< stopped by ct_tolerance
  bool out_of_time = false;  ///< stopped by max_wall_s
  double wall_s = 0.0;
  double s_per_iteration = 0.0;
  int cells = 0;
  std::vector<double> wall_pressure_Pa;  ///< per boundary face (boundary-local); 0 off the wall
};

/// Called after every pseudo-time iteration with the solver in its state after it (field
/// diagnostics: probes, regional averages, dumps; bench/caradonna_tung.cpp --probes).
using HoverObserver = std::function<void(int iteration, const flow::EulerSolver& solver)>;

/// Solves the hover of the rotor on `grid` (isolated-rotor grid: the wall boundary `wall`, every
/// other boundary a characteristic far field in still air). on_sample (if set) gets every
/// history sample as it is taken (for CSV written as it goes), on_iteration (if set) the solver
/// after every iteration. Throws ConfigError for bad options or a grid without the wall,
/// PhysicsError if the state breaks down.
HoverCfdResult solve_hover(const mesh::TetMesh& grid, const HoverCfdOptions& opt,
                           const std::function<void(const HoverSample&)>& on_sample = {},
                           const HoverObserver& on_iteration = {});

/// Checks the options every isolated-rotor solve needs (speed, spin, radius, air, far-field
/// kind); throws ConfigError naming the key. solve_hover checks its steady options besides.
void check_rotor_options(const HoverCfdOptions& opt);

/// The boundary table of an isolated-rotor grid: `opt.wall` a slip wall, every other tag the far
/// field of kind opt.farfield in still air (opt's density and pressure). Throws ConfigError if
/// the grid has no boundary `opt.wall` (listing the ones it has).
std::vector<flow::BoundaryCondition> hover_boundaries(const mesh::TetMesh& grid,
                                                      const HoverCfdOptions& opt);

/// The wall pressure the scheme applied in s's last residual evaluation, per boundary face
/// (boundary-local; 0 off the wall `wall`): p_w = F_m . S / |S|^2, a slip wall's momentum flux
/// being p_w S, with S the area vector as the grid is placed now (Pa).
void hover_wall_pressures(const flow::EulerSolver& s, const std::string& wall,
                          std::vector<double>& p);

/// Thrust and torque from per-boundary-face wall pressures (exact for face-constant pressure:
/// F = sum (p_f - p_inf) S_f, S_f out of the fluid).
/// The blade-element-momentum thrust coefficient of an untwisted (or linearly twisted) rotor in
/// hover, C_T = (sigma a / 6) (theta_75 - 3 lambda / 2), lambda = sqrt(C_T / 2) [Leishman,
/// Principles of Helicopter Aerodynamics, Eq. (3.58) with uniform inflow]: the initial guess of
/// initial_inflow_ct (sigma: solidity, a: lift slope per rad, theta_75: pitch at 0.75 R, rad).
double bem_hover_ct(double solidity, double lift_slope_per_rad, double theta75_rad);

HoverLoads integrate_hover_loads(const mesh::TetMesh& grid, const std::vector<double>& wall_p_Pa,
                                 const HoverCfdOptions& opt);

/// One point of a chordwise pressure distribution.
struct CpPoint {
  double x_over_c = 0.0;
  double cp = 0.0;
  bool upper = true;  ///< suction (+z-facing) side
};

/// The chordwise Cp at radius r_over_R * R on the blade whose span lies along azimuth
/// blade_azimuth_rad: the wall faces the cylinder r = const cuts, each giving its pressure at
/// the chord position of its cut's midpoint. The chord is the longest distance between cut
/// points (leading to trailing edge); x/c from the leading edge; sorted by side, then x/c.
std::vector<CpPoint> chordwise_cp(const mesh::TetMesh& grid, const std::vector<double>& wall_p_Pa,
                                  const HoverCfdOptions& opt, double r_over_R,
                                  double blade_azimuth_rad = 0.0);

}  // namespace evtol::aero
