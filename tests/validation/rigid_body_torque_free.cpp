// Torque-free asymmetric rigid body (Euler's equations with M = 0): kinetic energy and the
// angular momentum in world axes are invariants (Goldstein §5.6). With RK4 at 1 ms over 100 s
// their relative drift must stay below 1e-9; a spin about the intermediate principal axis is
// unstable and flips (Dzhanibekov effect; Landau & Lifshitz, Mechanics, §37).
#include <gtest/gtest.h>

#include "evtol/body/rigid_body.hpp"

namespace evtol::body {
namespace {

auto no_load = [](double, const RigidBodyState&) { return Wrench{}; };

TEST(RigidBodyTorqueFree, ConservesEnergyAndAngularMomentum) {
  Eigen::Matrix3d inertia;
  inertia << 51.0, 2.0, -1.5, 2.0, 319.0, 3.0, -1.5, 3.0, 326.0;  // full tensor, asymmetric
  RigidBody rb({400.0, inertia, 0.0});
  RigidBodyState s;
  s.omega_body_rad_s = {0.4, -0.3, 0.25};
  s.quat_world_from_body = rpy_to_quat({0.1, 0.2, 0.3});
  const double e0 = rb.rotational_energy_J(s);
  const Eigen::Vector3d h0 = rb.angular_momentum_world(s);
  double max_de = 0.0, max_dh = 0.0;
  for (int i = 1; i <= 100000; ++i) {
    s = rk4_step(rb, s, 1e-3, no_load);
    if (i % 1000 == 0) {
      max_de = std::max(max_de, std::abs(rb.rotational_energy_J(s) - e0) / e0);
      max_dh = std::max(max_dh, (rb.angular_momentum_world(s) - h0).norm() / h0.norm());
    }
  }
  RecordProperty("max_rel_energy_drift", std::to_string(max_de));
  RecordProperty("max_rel_momentum_drift", std::to_string(max_dh));
  EXPECT_LT(max_de, 1e-9);
  EXPECT_LT(max_dh, 1e-9);
}

TEST(RigidBodyTorqueFree, IntermediateAxisSpinFlips) {
  // Principal moments I1 < I2 < I3; spin about axis 2 with a tiny perturbation.
  RigidBody rb({1.0, Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal(), 0.0});
  RigidBodyState s;
  s.omega_body_rad_s = {1e-4, 2.0, 1e-4};
  double min_wy = s.omega_body_rad_s.y(), t_flip = -1.0;
  RigidBodyState stable = s;
  stable.omega_body_rad_s = {2.0, 1e-4, 1e-4};  // about the minor axis: stable
  double min_wx_stable = 2.0;
  for (int i = 1; i <= 30000; ++i) {
    s = rk4_step(rb, s, 1e-3, no_load);
    stable = rk4_step(rb, stable, 1e-3, no_load);
    min_wy = std::min(min_wy, s.omega_body_rad_s.y());
    min_wx_stable = std::min(min_wx_stable, stable.omega_body_rad_s.x());
    if (t_flip < 0.0 && s.omega_body_rad_s.y() < 0.0) t_flip = i * 1e-3;
  }
  EXPECT_LT(min_wy, -1.9) << "the intermediate-axis spin must reverse";
  EXPECT_GT(t_flip, 0.0);
  EXPECT_GT(min_wx_stable, 1.99) << "the minor-axis spin must stay put";
  RecordProperty("first_flip_s", std::to_string(t_flip));
}

}  // namespace
}  // namespace evtol::body
