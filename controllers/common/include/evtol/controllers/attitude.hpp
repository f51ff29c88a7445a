#pragma once
// Attitude inversion from a desired acceleration, and the attitude error. Frames: world z up;
// body x forward, y left, z up; quaternions rotate body vectors into world. Euler angles are
// z-y-x (yaw ψ, pitch θ, roll φ): R = Rz(ψ) Ry(θ) Rx(φ). With y to the LEFT, a positive pitch
// (about +y) moves the nose (+x) towards −z: positive pitch is NOSE DOWN in our frames.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace evtol::controllers {

struct ThrustAttitude {
  Eigen::Quaterniond q_world_from_body_des = Eigen::Quaterniond::Identity();
  Eigen::Vector3d rpy_des_rad = Eigen::Vector3d::Zero();
  double thrust_N = 0.0;  ///< collective thrust along the body z axis
};

/// z-y-x Euler angles (roll, pitch, yaw) of a rotation matrix.
inline Eigen::Vector3d rpy_from_matrix(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}
inline Eigen::Quaterniond quat_from_rpy(const Eigen::Vector3d& rpy_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(rpy_rad.z(), Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(rpy_rad.y(), Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(rpy_rad.x(), Eigen::Vector3d::UnitX()));
}

/// Thrust vector inversion (Mellinger & Kumar, ICRA 2011; geometric form of PX4 ControlMath
/// bodyzToAttitude, physics-reference §5.2), in our z-up frames: f = a_des − g_vec with
/// g_vec = (0, 0, −g); thrust axis b_z = f/|f|; b_x = normalize(y_C × b_z) with
/// y_C = (−sin ψ, cos ψ, 0) (so the z-y-x yaw of R_des is exactly ψ); b_y = b_z × b_x;
/// R_des = [b_x b_y b_z]. Tilt compensation: the
/// thrust is T = m f·b_z(current), so the vertical force stays right while the attitude lags.
inline ThrustAttitude invert_acceleration(const Eigen::Vector3d& acc_des_world_m_s2, double yaw_rad,
                                          double mass_kg, double gravity_m_s2,
                                          const Eigen::Quaterniond& q_world_from_body_now) {
  Eigen::Vector3d f = acc_des_world_m_s2 + Eigen::Vector3d(0.0, 0.0, gravity_m_s2);
  if (f.norm() < 1e-6) f = Eigen::Vector3d(0.0, 0.0, 1e-6);
  const Eigen::Vector3d b_z = f.normalized();
  const Eigen::Vector3d y_c(-std::sin(yaw_rad), std::cos(yaw_rad), 0.0);
  Eigen::Vector3d b_x = y_c.cross(b_z);
  if (b_x.norm() < 1e-6) b_x = Eigen::Vector3d(std::cos(yaw_rad), std::sin(yaw_rad), 0.0);
  b_x.normalize();
  const Eigen::Vector3d b_y = b_z.cross(b_x);
  Eigen::Matrix3d r;
  r.col(0) = b_x;
  r.col(1) = b_y;
  r.col(2) = b_z;
  ThrustAttitude out;
  out.q_world_from_body_des = Eigen::Quaterniond(r).normalized();
  out.rpy_des_rad = rpy_from_matrix(r);
  const Eigen::Vector3d b_z_now = q_world_from_body_now * Eigen::Vector3d::UnitZ();
  out.thrust_N = std::max(0.0, mass_kg * f.dot(b_z_now));
  return out;
}

/// Attitude error as a body-frame rotation vector from the quaternion error
/// q_e = q_now⁻¹ q_des (shortest way, w ≥ 0): e = 2 sign(w) vec(q_e) ≈ θ·axis for small errors.
inline Eigen::Vector3d attitude_error_body(const Eigen::Quaterniond& q_now,
                                           const Eigen::Quaterniond& q_des) {
  Eigen::Quaterniond qe = q_now.conjugate() * q_des;
  if (qe.w() < 0.0) qe.coeffs() = -qe.coeffs();
  return 2.0 * qe.vec();
}

}  // namespace evtol::controllers
