#pragma once
// Rotors and their motors: the geometry the mixer and the rigid body need, and the first-order
// motor lag dω/dt = (ω_cmd − ω)/τ with the command clamped to [ω_min, ω_max].
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "evtol/body/rigid_body.hpp"
#include "evtol/config/vehicle.hpp"

namespace evtol::body {

/// One rotor, body frame, positions relative to the body origin (the CG offset is applied by
/// the users of this struct).
struct RotorSpec {
  Eigen::Vector3d position_body_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_body = Eigen::Vector3d::UnitZ();  ///< unit thrust direction
  int spin_direction = 1;            ///< +1: rotor angular velocity along +axis
  double thrust_coeff_N_s2 = 0.0;    ///< A in T = A ω²
  double torque_coeff_N_m_s2 = 0.0;  ///< B in Q = B ω²
  double inertia_kg_m2 = 0.0;        ///< polar moment of inertia (gyroscopic terms)
  double motor_time_constant_s = 0.0;
  double omega_min_rad_s = 0.0;
  double omega_max_rad_s = 0.0;
  double omega_hover_rad_s = 0.0;
};

std::vector<RotorSpec> rotor_specs(const config::VehicleConfig& vehicle);

/// The motors of all rotors. The command is held constant over a step (zero-order hold), so the
/// lag is integrated exactly: ω(t+h) = ω_c + (ω(t) − ω_c) e^{−h/τ} (linear first-order ODE);
/// τ = 0 means an ideal motor (ω = ω_c). The command is clamped to [ω_min, ω_max], so the exact
/// solution stays inside the limits. Allocation-free after construction.
class MotorBank {
 public:
  explicit MotorBank(std::span<const RotorSpec> rotors);

  [[nodiscard]] std::size_t size() const { return omega_.size(); }
  /// Sets the commands (clamped to the limits; the clamped values are kept and returned by command()).
  void set_command(std::span<const double> omega_cmd_rad_s);
  /// Sets actual speeds directly (initial conditions), clamped to the limits.
  void set_omega(std::span<const double> omega_rad_s);

  /// Speeds and accelerations at time t + h within the current step (0 <= h), exact.
  void omega_at(double h, std::span<double> out_omega_rad_s) const;
  void omega_dot_at(double h, std::span<double> out_omega_dot_rad_s2) const;
  /// The speeds at dt/2 and dt and the accelerations at 0, dt/2 and dt of the step prepare(dt)
  /// was called for: the RK4 stage values in one pass (omega_end equals omega() after advance).
  void stage_values(std::span<double> omega_half, std::span<double> omega_end,
                    std::span<double> omega_dot_0, std::span<double> omega_dot_half,
                    std::span<double> omega_dot_end) const;
  /// Advances the state by dt under the current command.
  void advance(double dt);
  /// Caches e^{−h/τ} for h = dt/2 and dt (the RK4 stage times), so that omega_at/omega_dot_at
  /// and advance() at those offsets evaluate no exponential (the loop's hot path).
  void prepare(double dt);

  [[nodiscard]] std::span<const double> omega() const { return omega_; }
  [[nodiscard]] std::span<const double> command() const { return cmd_; }

 private:
  [[nodiscard]] double decay(std::size_t i, double h) const;
  std::vector<double> tau_, min_, max_, omega_, cmd_;
  std::vector<double> decay_half_, decay_full_;  // e^{−(dt/2)/τ}, e^{−dt/τ}; 0 for τ = 0
  double dt_cached_ = -1.0;
};

/// The rotors' resultant wrench about the CG, body axes, from their thrusts T_i, torques Q_i,
/// speeds ω_i and accelerations dω_i/dt: F = Σ T_i a_i; M = Σ T_i (r_i × a_i) − Σ σ_i (Q_i +
/// I_i dω_i/dt) a_i − Ω × Σ σ_i I_i ω_i a_i (moment arm r_i = hub − CG, spin sign σ_i, axis a_i;
/// the last term is the rotors' gyroscopic torque, Stepaniak 2008 eq. 2.20). Per-rotor geometry is
/// kept as structure of arrays so the sums vectorise; allocation-free after construction.
class RotorWrench {
 public:
  RotorWrench(std::span<const RotorSpec> rotors, const Eigen::Vector3d& cg_body_m);
  [[nodiscard]] std::size_t size() const { return ax_.size(); }
  [[nodiscard]] Wrench operator()(const Eigen::Vector3d& omega_body_rad_s,
                                  std::span<const double> thrust_N,
                                  std::span<const double> torque_N_m,
                                  std::span<const double> omega_rad_s,
                                  std::span<const double> omega_dot_rad_s2) const;
  /// The force alone, Σ T_i a_i [N, body].
  [[nodiscard]] Eigen::Vector3d force_body_N(std::span<const double> thrust_N) const;

 private:
  std::vector<double> ax_, ay_, az_;  // a_i
  std::vector<double> cx_, cy_, cz_;  // r_i × a_i
  std::vector<double> sigma_, sigma_inertia_;  // σ_i, σ_i I_i
};

}  // namespace evtol::body
