#include "evtol/body/rigid_body.hpp"

#include <algorithm>
#include <cmath>

namespace evtol::body {

RigidBody::RigidBody(const RigidBodyParams& params)
    : params_(params),
      inertia_inv_(params.inertia_body_kg_m2.inverse()),
      inv_mass_per_kg_(1.0 / params.mass_kg) {}

double RigidBody::rotational_energy_J(const RigidBodyState& s) const {
  return 0.5 * s.omega_body_rad_s.dot(params_.inertia_body_kg_m2 * s.omega_body_rad_s);
}

Eigen::Vector3d RigidBody::angular_momentum_world(const RigidBodyState& s) const {
  return s.quat_world_from_body.normalized().toRotationMatrix() *
         (params_.inertia_body_kg_m2 * s.omega_body_rad_s);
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
