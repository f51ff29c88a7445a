#include "evtol/body/rigid_body.hpp"

#include <algorithm>
#include <cmath>

namespace evtol::body {

RigidBody::RigidBody(const RigidBodyParams& params)
    : params_(params), inertia_inv_(params.inertia_body_kg_m2.inverse()) {}

Eigen::Vector3d RigidBody::acc_world_m_s2(const RigidBodyState& s,
                                          const Eigen::Vector3d& force_body_N) const {
  // Stage quaternions are not unit; rotate with the normalised one without forming it or R:
  // R(q/|q|) v = v + (2/|q|^2) (w c + u × c), c = u × v, q = (w, u) (Rodrigues' formula in
  // quaternion form, Diebel 2006 eq. 125 divided by |q|^2).
  const Eigen::Quaterniond& q = s.quat_world_from_body;
  const Eigen::Vector3d u = q.vec();
  const Eigen::Vector3d c = u.cross(force_body_N);
  const Eigen::Vector3d force_world =
      force_body_N + (2.0 / q.squaredNorm()) * (q.w() * c + u.cross(c));
  // Newton: m dv/dt = R F_b + m g (Goldstein §5.5).
  Eigen::Vector3d acc = force_world / params_.mass_kg;
  acc.z() -= params_.gravity_m_s2;
  return acc;
}

RigidBodyDerivative RigidBody::derivative(const RigidBodyState& s, const Wrench& wrench,
                                          bool attitude_fixed) const {
  RigidBodyDerivative d;
  d.vel_world_m_s = s.vel_world_m_s;
  d.acc_world_m_s2 = acc_world_m_s2(s, wrench.force_body_N);
  if (attitude_fixed) return d;  // q and Ω prescribed (paper §5.1 fixed-pitch maneuvers)
  const Eigen::Quaterniond& q = s.quat_world_from_body;
  const Eigen::Vector3d& w = s.omega_body_rad_s;
  // dq/dt = ½ q ⊗ (0, Ω) (Diebel 2006, eq. 149), Hamilton product expanded.
  d.quat_dot_wxyz << -0.5 * (q.x() * w.x() + q.y() * w.y() + q.z() * w.z()),
      0.5 * (q.w() * w.x() + q.y() * w.z() - q.z() * w.y()),
      0.5 * (q.w() * w.y() + q.z() * w.x() - q.x() * w.z()),
      0.5 * (q.w() * w.z() + q.x() * w.y() - q.y() * w.x());
  // Euler: I dΩ/dt = M − Ω × (I Ω) (Goldstein eq. 5.39').
  const Eigen::Vector3d h_body = params_.inertia_body_kg_m2 * w;
  d.omega_dot_body_rad_s2 = inertia_inv_ * (wrench.moment_body_N_m - w.cross(h_body));
  return d;
}

double RigidBody::rotational_energy_J(const RigidBodyState& s) const {
  return 0.5 * s.omega_body_rad_s.dot(params_.inertia_body_kg_m2 * s.omega_body_rad_s);
}

Eigen::Vector3d RigidBody::angular_momentum_world(const RigidBodyState& s) const {
  return s.quat_world_from_body.normalized().toRotationMatrix() *
         (params_.inertia_body_kg_m2 * s.omega_body_rad_s);
}

RigidBodyState add_scaled(const RigidBodyState& s, const RigidBodyDerivative& d, double h) {
  RigidBodyState o;
  o.pos_world_m = s.pos_world_m + h * d.vel_world_m_s;
  o.vel_world_m_s = s.vel_world_m_s + h * d.acc_world_m_s2;
  o.quat_world_from_body.coeffs() << s.quat_world_from_body.x() + h * d.quat_dot_wxyz[1],
      s.quat_world_from_body.y() + h * d.quat_dot_wxyz[2],
      s.quat_world_from_body.z() + h * d.quat_dot_wxyz[3],
      s.quat_world_from_body.w() + h * d.quat_dot_wxyz[0];
  o.omega_body_rad_s = s.omega_body_rad_s + h * d.omega_dot_body_rad_s2;
  return o;
}

Eigen::Vector3d quat_to_rpy(const Eigen::Quaterniond& q_in) {
  const Eigen::Quaterniond q = q_in.normalized();
  // z-y-x Tait–Bryan angles (Diebel 2006, eq. 290 with the 1-2-3 → 3-2-1 ordering).
  const double sinr_cosp = 2.0 * (q.w() * q.x() + q.y() * q.z());
  const double cosr_cosp = 1.0 - 2.0 * (q.x() * q.x() + q.y() * q.y());
  const double sinp = std::clamp(2.0 * (q.w() * q.y() - q.z() * q.x()), -1.0, 1.0);
  const double siny_cosp = 2.0 * (q.w() * q.z() + q.x() * q.y());
  const double cosy_cosp = 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z());
  return {std::atan2(sinr_cosp, cosr_cosp), std::asin(sinp), std::atan2(siny_cosp, cosy_cosp)};
}

Eigen::Quaterniond rpy_to_quat(const Eigen::Vector3d& rpy) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()));
}

}  // namespace evtol::body
