#pragma once
// 6-DOF Newton–Euler rigid body of the vehicle (centre of gravity as reference point).
// Frames (docs/conventions.md): world right-handed, z up; body x forward, y left, z up.
// Attitude is the unit quaternion q_world_from_body (rotates body vectors into world).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace evtol::body {

/// Standard gravity [m/s^2] (ISO 80000-3), acting along world -z.
inline constexpr double kStandardGravity_m_s2 = 9.80665;

/// Kinematic state of the rigid body. Position and velocity are those of the centre of gravity.
struct RigidBodyState {
  Eigen::Vector3d pos_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel_world_m_s = Eigen::Vector3d::Zero();
  Eigen::Quaterniond quat_world_from_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_body_rad_s = Eigen::Vector3d::Zero();
};

/// Time derivative of RigidBodyState (quaternion derivative as 4 coefficients w, x, y, z).
struct RigidBodyDerivative {
  Eigen::Vector3d vel_world_m_s = Eigen::Vector3d::Zero();        ///< d pos / dt
  Eigen::Vector3d acc_world_m_s2 = Eigen::Vector3d::Zero();       ///< d vel / dt
  Eigen::Vector4d quat_dot_wxyz = Eigen::Vector4d::Zero();        ///< d q / dt
  Eigen::Vector3d omega_dot_body_rad_s2 = Eigen::Vector3d::Zero();  ///< d omega / dt
};

/// External loads on the body, excluding gravity (added by RigidBody).
struct Wrench {
  Eigen::Vector3d force_body_N = Eigen::Vector3d::Zero();     ///< resultant force, body axes
  Eigen::Vector3d moment_body_N_m = Eigen::Vector3d::Zero();  ///< resultant moment about the CG, body axes
};

struct RigidBodyParams {
  double mass_kg = 1.0;
  Eigen::Matrix3d inertia_body_kg_m2 = Eigen::Matrix3d::Identity();  ///< about the CG, body axes
  double gravity_m_s2 = kStandardGravity_m_s2;  ///< magnitude, along world -z
};

/// Newton–Euler equations: m dv/dt = R F_b + m g;  I dΩ/dt = M_b − Ω × (I Ω)
/// (Goldstein, Classical Mechanics, 3rd ed., §5.5, Euler's equations in body axes);
/// dq/dt = ½ q ⊗ (0, Ω) (Diebel 2006, "Representing Attitude", eq. 149).
class RigidBody {
 public:
  explicit RigidBody(const RigidBodyParams& params);

  [[nodiscard]] const RigidBodyParams& params() const { return params_; }
  [[nodiscard]] const Eigen::Matrix3d& inertia_inverse() const { return inertia_inv_; }
  [[nodiscard]] Eigen::Vector3d gravity_world_m_s2() const {
    return {0.0, 0.0, -params_.gravity_m_s2};
  }

  /// The state derivative under `wrench`. If `attitude_fixed`, the rotational dynamics are
  /// bypassed (Ω and q held: the paper's §5.1 fixed-pitch maneuvers).
  [[nodiscard]] RigidBodyDerivative derivative(const RigidBodyState& s, const Wrench& wrench,
                                               bool attitude_fixed = false) const;
  /// The translational part alone: dv/dt = R F_b / m + g [m/s^2, world] (the moment is not needed).
  [[nodiscard]] Eigen::Vector3d acc_world_m_s2(const RigidBodyState& s,
                                               const Eigen::Vector3d& force_body_N) const;

  /// Rotational kinetic energy ½ Ωᵀ I Ω [J] and angular momentum in world axes R I Ω [kg m²/s].
  [[nodiscard]] double rotational_energy_J(const RigidBodyState& s) const;
  [[nodiscard]] Eigen::Vector3d angular_momentum_world(const RigidBodyState& s) const;

 private:
  RigidBodyParams params_;
  Eigen::Matrix3d inertia_inv_;
};

/// s + h * d (quaternion not normalised: RK4 stages use it unnormalised, the step normalises).
RigidBodyState add_scaled(const RigidBodyState& s, const RigidBodyDerivative& d, double h);

/// One classic 4th-order Runge–Kutta step (Hairer, Nørsett & Wanner, Solving ODE I, Table 1.2)
/// of length dt; `wrench_at(h, state)` returns the loads at time t + h for the stage state.
/// The quaternion is normalised at the end of the step.
template <class WrenchFn>
RigidBodyState rk4_step(const RigidBody& body, const RigidBodyState& s, double dt,
                        WrenchFn&& wrench_at, bool attitude_fixed = false) {
  const double h2 = 0.5 * dt;
  const RigidBodyDerivative k1 = body.derivative(s, wrench_at(0.0, s), attitude_fixed);
  const RigidBodyState s2 = add_scaled(s, k1, h2);
  const RigidBodyDerivative k2 = body.derivative(s2, wrench_at(h2, s2), attitude_fixed);
  const RigidBodyState s3 = add_scaled(s, k2, h2);
  const RigidBodyDerivative k3 = body.derivative(s3, wrench_at(h2, s3), attitude_fixed);
  const RigidBodyState s4 = add_scaled(s, k3, dt);
  const RigidBodyDerivative k4 = body.derivative(s4, wrench_at(dt, s4), attitude_fixed);
  RigidBodyDerivative avg;
  avg.vel_world_m_s = (k1.vel_world_m_s + 2.0 * (k2.vel_world_m_s + k3.vel_world_m_s) +
                       k4.vel_world_m_s) / 6.0;
  avg.acc_world_m_s2 = (k1.acc_world_m_s2 + 2.0 * (k2.acc_world_m_s2 + k3.acc_world_m_s2) +
                        k4.acc_world_m_s2) / 6.0;
  avg.quat_dot_wxyz =
      (k1.quat_dot_wxyz + 2.0 * (k2.quat_dot_wxyz + k3.quat_dot_wxyz) + k4.quat_dot_wxyz) / 6.0;
  avg.omega_dot_body_rad_s2 =
      (k1.omega_dot_body_rad_s2 + 2.0 * (k2.omega_dot_body_rad_s2 + k3.omega_dot_body_rad_s2) +
       k4.omega_dot_body_rad_s2) / 6.0;
  RigidBodyState out = add_scaled(s, avg, dt);
  out.quat_world_from_body.normalize();
  return out;
}

/// Roll, pitch, yaw [rad] (z-y-x Tait–Bryan: R = Rz(yaw) Ry(pitch) Rx(roll)) of a quaternion.
Eigen::Vector3d quat_to_rpy(const Eigen::Quaterniond& q_world_from_body);
/// Inverse of quat_to_rpy.
Eigen::Quaterniond rpy_to_quat(const Eigen::Vector3d& rpy_rad);

}  // namespace evtol::body
