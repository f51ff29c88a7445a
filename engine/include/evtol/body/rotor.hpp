#pragma once
// Rotors and their motors: the geometry the mixer and the rigid body need, and the first-order
// motor lag dω/dt = (ω_cmd − ω)/τ with the command clamped to [ω_min, ω_max].
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstring>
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

// inline: called in every RK4 stage (its result stays in registers for the rigid body)
inline Wrench RotorWrench::operator()(const Eigen::Vector3d& omega_body_rad_s,
                                      std::span<const double> thrust_N,
                                      std::span<const double> torque_N_m,
                                      std::span<const double> omega_rad_s,
                                      std::span<const double> omega_dot_rad_s2) const {
  // Rotors in pairs, two lanes per sum (GCC/Clang vector extension): halves the chain of
  // dependent additions that bounded this loop's latency inside every RK4 stage.
  using V2 = double __attribute__((vector_size(16)));
  auto load2 = [](const double* p) {
    V2 v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  const std::size_t n = ax_.size(), pairs = n / 2;
  V2 f0{}, f1{}, f2{}, m0{}, m1{}, m2{}, h0{}, h1{}, h2{};
  for (std::size_t k = 0; k < pairs; ++k) {
    const std::size_t i = 2 * k;
    const V2 t = load2(&thrust_N[i]), ax = load2(&ax_[i]), ay = load2(&ay_[i]), az = load2(&az_[i]);
    // Reaction of the aerodynamic torque and of the rotor's angular acceleration on the motor
    // (Newton's third law): −σ (Q + I dω/dt) a; rotor angular momentum σ I ω along a.
    const V2 react = load2(&sigma_[i]) * load2(&torque_N_m[i]) +
                     load2(&sigma_inertia_[i]) * load2(&omega_dot_rad_s2[i]);
    const V2 h = load2(&sigma_inertia_[i]) * load2(&omega_rad_s[i]);
    f0 += t * ax;
    f1 += t * ay;
    f2 += t * az;
    m0 += t * load2(&cx_[i]) - react * ax;
    m1 += t * load2(&cy_[i]) - react * ay;
    m2 += t * load2(&cz_[i]) - react * az;
    h0 += h * ax;
    h1 += h * ay;
    h2 += h * az;
  }
  double fx = f0[0] + f0[1], fy = f1[0] + f1[1], fz = f2[0] + f2[1];
  double mx = m0[0] + m0[1], my = m1[0] + m1[1], mz = m2[0] + m2[1];
  double hx = h0[0] + h0[1], hy = h1[0] + h1[1], hz = h2[0] + h2[1];
  if (n % 2 != 0) {  // the odd last rotor
    const std::size_t i = n - 1;
    const double t = thrust_N[i];
    const double react = sigma_[i] * torque_N_m[i] + sigma_inertia_[i] * omega_dot_rad_s2[i];
    const double h = sigma_inertia_[i] * omega_rad_s[i];
    fx += t * ax_[i];
    fy += t * ay_[i];
    fz += t * az_[i];
    mx += t * cx_[i] - react * ax_[i];
    my += t * cy_[i] - react * ay_[i];
    mz += t * cz_[i] - react * az_[i];
    hx += h * ax_[i];
    hy += h * ay_[i];
    hz += h * az_[i];
  }
  Wrench w;
  w.force_body_N = {fx, fy, fz};
  // Gyroscopic torque −Ω × Σ σ I ω a (d/dt of the rotor momentum in the rotating body frame).
  w.moment_body_N_m = Eigen::Vector3d(mx, my, mz) - omega_body_rad_s.cross(Eigen::Vector3d(hx, hy, hz));
  return w;
}

}  // namespace evtol::body
