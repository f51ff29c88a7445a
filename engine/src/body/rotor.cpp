#include "evtol/body/rotor.hpp"

#include <algorithm>
#include <cmath>

namespace evtol::body {

std::vector<RotorSpec> rotor_specs(const config::VehicleConfig& vehicle) {
  std::vector<RotorSpec> out;
  out.reserve(vehicle.rotors.size());
  for (const auto& r : vehicle.rotors) {
    RotorSpec s;
    s.position_body_m = r.position_m;
    s.axis_body = r.axis.normalized();
    s.spin_direction = r.spin_direction >= 0 ? 1 : -1;
    s.thrust_coeff_N_s2 = r.thrust_coeff_N_s2;
    s.torque_coeff_N_m_s2 = r.torque_coeff_N_m_s2;
    s.inertia_kg_m2 = r.inertia_kg_m2;
    s.motor_time_constant_s = r.motor_time_constant_s;
    s.omega_min_rad_s = r.omega_min_rad_s;
    s.omega_max_rad_s = r.omega_max_rad_s;
    s.omega_hover_rad_s = r.omega_hover_rad_s;
    out.push_back(s);
  }
  return out;
}

MotorBank::MotorBank(std::span<const RotorSpec> rotors) {
  for (const auto& r : rotors) {
    tau_.push_back(r.motor_time_constant_s);
    min_.push_back(r.omega_min_rad_s);
    max_.push_back(std::max(r.omega_max_rad_s, r.omega_min_rad_s));
    omega_.push_back(std::clamp(r.omega_hover_rad_s, min_.back(), max_.back()));
    cmd_.push_back(omega_.back());
  }
}

void MotorBank::set_command(std::span<const double> omega_cmd_rad_s) {
  for (std::size_t i = 0; i < cmd_.size(); ++i)
    cmd_[i] = std::clamp(omega_cmd_rad_s[i], min_[i], max_[i]);
}

void MotorBank::set_omega(std::span<const double> omega_rad_s) {
  for (std::size_t i = 0; i < omega_.size(); ++i)
    omega_[i] = std::clamp(omega_rad_s[i], min_[i], max_[i]);
}

void MotorBank::prepare(double dt) {
  dt_cached_ = dt;
  decay_half_.resize(tau_.size());
  decay_full_.resize(tau_.size());
  for (std::size_t i = 0; i < tau_.size(); ++i) {
    decay_half_[i] = tau_[i] > 0.0 ? std::exp(-0.5 * dt / tau_[i]) : 0.0;
    decay_full_[i] = tau_[i] > 0.0 ? std::exp(-dt / tau_[i]) : 0.0;
  }
}

double MotorBank::decay(std::size_t i, double h) const {
  if (h == 0.0) return 1.0;
  if (h == dt_cached_) return decay_full_[i];
  if (h == 0.5 * dt_cached_) return decay_half_[i];
  return tau_[i] > 0.0 ? std::exp(-h / tau_[i]) : 0.0;
}

// Exact solution of dω/dt = (ω_c − ω)/τ with ω_c constant: ω(h) = ω_c + (ω0 − ω_c) e^{−h/τ}.
void MotorBank::omega_at(double h, std::span<double> out) const {
  for (std::size_t i = 0; i < omega_.size(); ++i) {
    out[i] = tau_[i] <= 0.0 ? cmd_[i] : cmd_[i] + (omega_[i] - cmd_[i]) * decay(i, h);
  }
}

void MotorBank::omega_dot_at(double h, std::span<double> out) const {
  for (std::size_t i = 0; i < omega_.size(); ++i) {
    out[i] = tau_[i] <= 0.0 ? 0.0 : (cmd_[i] - omega_[i]) / tau_[i] * decay(i, h);
  }
}

void MotorBank::stage_values(std::span<double> omega_half, std::span<double> omega_end,
                             std::span<double> omega_dot_0, std::span<double> omega_dot_half,
                             std::span<double> omega_dot_end) const {
  for (std::size_t i = 0; i < omega_.size(); ++i) {
    const double c = cmd_[i], d = omega_[i] - c;
    if (tau_[i] <= 0.0) {
      omega_half[i] = omega_end[i] = c;
      omega_dot_0[i] = omega_dot_half[i] = omega_dot_end[i] = 0.0;
      continue;
    }
    // The same expressions as omega_at / omega_dot_at / advance at h = dt/2 and dt.
    omega_half[i] = c + d * decay_half_[i];
    omega_end[i] = c + d * decay_full_[i];
    const double rate = -d / tau_[i];
    omega_dot_0[i] = rate;
    omega_dot_half[i] = rate * decay_half_[i];
    omega_dot_end[i] = rate * decay_full_[i];
  }
}

void MotorBank::advance(double dt) {
  for (std::size_t i = 0; i < omega_.size(); ++i) {
    omega_[i] = tau_[i] <= 0.0 ? cmd_[i] : cmd_[i] + (omega_[i] - cmd_[i]) * decay(i, dt);
  }
}

RotorWrench::RotorWrench(std::span<const RotorSpec> rotors, const Eigen::Vector3d& cg_body_m) {
  for (const auto& r : rotors) {
    const Eigen::Vector3d c = (r.position_body_m - cg_body_m).cross(r.axis_body);
    ax_.push_back(r.axis_body.x());
    ay_.push_back(r.axis_body.y());
    az_.push_back(r.axis_body.z());
    cx_.push_back(c.x());
    cy_.push_back(c.y());
    cz_.push_back(c.z());
    sigma_.push_back(r.spin_direction);
    sigma_inertia_.push_back(r.spin_direction * r.inertia_kg_m2);
  }
}

Eigen::Vector3d RotorWrench::force_body_N(std::span<const double> thrust_N) const {
  double fx = 0, fy = 0, fz = 0;
  for (std::size_t i = 0; i < ax_.size(); ++i) {
    fx += thrust_N[i] * ax_[i];
    fy += thrust_N[i] * ay_[i];
    fz += thrust_N[i] * az_[i];
  }
  return {fx, fy, fz};
}

}  // namespace evtol::body
