#pragma once
// Test vehicles built in code (no dependence on the YAML loaders or the shipped vehicle files):
// a coaxial octorotor (4 arms x 2 counter-rotating rotors) and a 12-rotor ring with axes tilted
// inwards (a dome-like layout), plus a minimal scenario around them.
#include <cmath>
#include <numbers>

#include "evtol/config/scenario.hpp"
#include "evtol/config/vehicle.hpp"

namespace evtol::test {

inline config::RotorConfig base_rotor(double a, double b) {
  config::RotorConfig r;
  r.diameter_m = 1.3;
  r.thrust_coeff_N_s2 = a;
  r.torque_coeff_N_m_s2 = b;
  r.inertia_kg_m2 = 0.35;
  r.motor_time_constant_s = 0.05;
  r.omega_min_rad_s = 20.0;
  r.omega_max_rad_s = 300.0;
  return r;
}

/// Coaxial X octorotor, 400 kg, hover speed set exactly from m g = N A ω².
inline config::VehicleConfig octo_vehicle() {
  config::VehicleConfig v;
  v.name = "test_octo";
  v.mass_kg = 400.0;
  v.inertia_kg_m2 = Eigen::Vector3d(51.0, 319.0, 326.0).asDiagonal();
  const double a = 0.012, b = 0.00045;
  const double w_hover = std::sqrt(v.mass_kg * 9.80665 / (8 * a));
  for (int arm = 0; arm < 4; ++arm) {
    const double ang = std::numbers::pi / 4 + arm * std::numbers::pi / 2;
    for (int level = 0; level < 2; ++level) {
      config::RotorConfig r = base_rotor(a, b);
      r.name = "rotor_" + std::to_string(2 * arm + level + 1);
      r.position_m = {1.7 * std::cos(ang), 1.7 * std::sin(ang), level == 0 ? 0.35 : -0.05};
      r.spin_direction = ((arm + level) % 2 == 0) ? 1 : -1;
      r.coaxial_partner = 2 * arm + (1 - level);
      r.omega_hover_rad_s = w_hover;
      v.rotors.push_back(r);
    }
  }
  return v;
}

/// 12 rotors on a ring, axes tilted 10° inwards, alternating spin, CG offset from the origin
/// (`cg_x_m` ≠ 0 breaks the symmetry: unequal rotor speeds then leave a small side force from
/// the tilted axes, so hover is no longer an exact equilibrium at level attitude).
inline config::VehicleConfig dodeca_vehicle(double cg_x_m = 0.05) {
  config::VehicleConfig v;
  v.name = "test_dodeca";
  v.mass_kg = 1400.0;
  v.inertia_kg_m2 << 4560.0, 0.0, 35.0, 0.0, 4570.0, 0.0, 35.0, 0.0, 7580.0;
  v.cg_m = {cg_x_m, 0.0, 0.3};
  const double a = 0.03, b = 0.0012, tilt = 10.0 * std::numbers::pi / 180.0;
  const double w_hover = std::sqrt(v.mass_kg * 9.80665 / (12 * a * std::cos(tilt)));
  for (int i = 0; i < 12; ++i) {
    const double ang = i * std::numbers::pi / 6;
    config::RotorConfig r = base_rotor(a, b);
    r.name = "rotor_" + std::to_string(i + 1);
    r.position_m = {4.0 * std::cos(ang), 4.0 * std::sin(ang), 0.5 + 0.3 * std::cos(2 * ang)};
    // Tilted inwards: the axis leans towards the vehicle centre.
    r.axis = Eigen::Vector3d(-std::sin(tilt) * std::cos(ang), -std::sin(tilt) * std::sin(ang),
                             std::cos(tilt));
    r.spin_direction = (i % 2 == 0) ? 1 : -1;
    r.omega_hover_rad_s = w_hover;
    r.omega_max_rad_s = 400.0;
    v.rotors.push_back(r);
  }
  return v;
}

inline config::ScenarioConfig scenario_for(config::VehicleConfig v, double t_end_s = 1.0) {
  config::ScenarioConfig s;
  s.name = "test";
  s.file = "test_scenario.yaml";
  s.vehicle = std::move(v);
  s.controller.type = "callback";
  s.aero.type = "rpm";
  s.time.dt_s = 1e-3;
  s.time.record_dt_s = 2e-3;
  s.time.t_end_s = t_end_s;
  return s;
}

/// Four-phase route: ascend h, forward L, descend h.
inline config::RouteConfig four_phase_route(double h = 5.0, double length = 50.0) {
  config::RouteConfig r;
  r.name = "four_phase";
  r.switch_threshold_m = 0.3;
  auto wp = [](double x, double z, const char* phase) {
    config::Waypoint w;
    w.position_world_m = {x, 0.0, z};
    w.phase = phase;
    return w;
  };
  r.waypoints = {wp(0, 0, ""), wp(0, h, "ascent"), wp(length, h, "forward"),
                 wp(length, 0, "descent")};
  return r;
}

}  // namespace evtol::test
