#pragma once
// Attitude inversion from a desired acceleration, and the attitude error. Frames: world z up;
// body x forward, y left, z up; quaternions rotate body vectors into world. Euler angles are
// z-y-x (yaw ψ, pitch θ, roll φ): R = Rz(ψ) Ry(θ) Rx(φ). With y to the LEFT, a positive pitch
// (about +y) moves the nose (+x) towards −z: positive pitch is NOSE DOWN in our frames.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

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
/// sin ψ and cos ψ of the yaw target, recomputed only when ψ changes (the route heading is
/// constant along a segment); a cache, not controller state.
struct YawTrig {
  double yaw_rad = std::numeric_limits<double>::quiet_NaN(), sin_yaw = 0.0, cos_yaw = 1.0;
  void update(double yaw) {
    if (yaw == yaw_rad) return;
    yaw_rad = yaw;
    sin_yaw = std::sin(yaw);
    cos_yaw = std::cos(yaw);
  }
};

inline ThrustAttitude invert_acceleration(const Eigen::Vector3d& acc_des_world_m_s2,
                                          const YawTrig& yaw, double mass_kg, double gravity_m_s2,
                                          const Eigen::Quaterniond& q_world_from_body_now) {
  Eigen::Vector3d f = acc_des_world_m_s2 + Eigen::Vector3d(0.0, 0.0, gravity_m_s2);
  double f_norm = f.norm();  // each norm once (as Eigen's normalized(): v / sqrt(|v|^2))
  if (f_norm < 1e-6) {
    f = Eigen::Vector3d(0.0, 0.0, 1e-6);
    f_norm = f.norm();
  }
  const Eigen::Vector3d b_z = f / f_norm;
  const Eigen::Vector3d y_c(-yaw.sin_yaw, yaw.cos_yaw, 0.0);
  Eigen::Vector3d b_x = y_c.cross(b_z);
  double bx_norm = b_x.norm();
  if (bx_norm < 1e-6) {
    b_x = Eigen::Vector3d(yaw.cos_yaw, yaw.sin_yaw, 0.0);
    bx_norm = b_x.norm();
  }
  b_x /= bx_norm;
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

inline ThrustAttitude invert_acceleration(const Eigen::Vector3d& acc_des_world_m_s2, double yaw_rad,
                                          double mass_kg, double gravity_m_s2,
                                          const Eigen::Quaterniond& q_world_from_body_now) {
  YawTrig yaw;
  yaw.update(yaw_rad);
  return invert_acceleration(acc_des_world_m_s2, yaw, mass_kg, gravity_m_s2, q_world_from_body_now);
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
