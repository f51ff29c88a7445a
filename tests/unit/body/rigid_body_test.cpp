#include "evtol/body/rigid_body.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "evtol/body/rotor.hpp"

namespace evtol::body {
namespace {

TEST(RigidBody, FreeFallIsExactToRounding) {
  RigidBody rb({400.0, Eigen::Vector3d(51, 319, 326).asDiagonal(), kStandardGravity_m_s2});
  RigidBodyState s;
  s.pos_world_m = {1.0, 2.0, 100.0};
  s.vel_world_m_s = {3.0, 0.0, 1.0};
  const double dt = 1e-3;
  auto no_load = [](double, const RigidBodyState&) { return Wrench{}; };
  for (int i = 0; i < 2000; ++i) s = rk4_step(rb, s, dt, no_load);
  const double t = 2.0;
  // x = x0 + v0 t − ½ g t² (RK4 is exact for this quadratic solution).
  EXPECT_NEAR(s.pos_world_m.x(), 1.0 + 3.0 * t, 1e-11);
  EXPECT_NEAR(s.pos_world_m.y(), 2.0, 1e-12);
  EXPECT_NEAR(s.pos_world_m.z(), 100.0 + t - 0.5 * kStandardGravity_m_s2 * t * t, 1e-10);
  EXPECT_NEAR(s.vel_world_m_s.z(), 1.0 - kStandardGravity_m_s2 * t, 1e-11);
  EXPECT_NEAR(s.quat_world_from_body.angularDistance(Eigen::Quaterniond::Identity()), 0.0, 1e-15);
}

TEST(RigidBody, ForceIsAppliedInBodyAxes) {
  RigidBody rb({2.0, Eigen::Matrix3d::Identity(), 0.0});
  RigidBodyState s;
  s.quat_world_from_body = rpy_to_quat({0.0, 0.0, std::numbers::pi / 2});  // yaw 90°
  Wrench w;
  w.force_body_N = {2.0, 0.0, 0.0};  // body x = world y
  const auto d = rb.derivative(s, w);
  EXPECT_NEAR(d.acc_world_m_s2.x(), 0.0, 1e-15);
  EXPECT_NEAR(d.acc_world_m_s2.y(), 1.0, 1e-15);
}

TEST(RigidBody, ConstantBodyRateIntegratesToTheRightAttitude) {
  RigidBody rb({1.0, Eigen::Matrix3d::Identity(), 0.0});  // spherical: Ω stays constant
  RigidBodyState s;
  s.omega_body_rad_s = {0.0, 0.0, 0.5};
  auto no_load = [](double, const RigidBodyState&) { return Wrench{}; };
  for (int i = 0; i < 1000; ++i) s = rk4_step(rb, s, 1e-3, no_load);
  EXPECT_NEAR(quat_to_rpy(s.quat_world_from_body).z(), 0.5, 1e-12);
  EXPECT_NEAR(s.quat_world_from_body.norm(), 1.0, 1e-15);
}

TEST(RigidBody, FixedAttitudeBypassesRotation) {
  RigidBody rb({1.0, Eigen::Matrix3d::Identity(), kStandardGravity_m_s2});
  RigidBodyState s;
  s.quat_world_from_body = rpy_to_quat({0.0, 0.2618, 0.0});  // nose down 15° (pitch > 0)
  Wrench w;
  w.moment_body_N_m = {10.0, 10.0, 10.0};
  w.force_body_N = {0.0, 0.0, kStandardGravity_m_s2};
  const auto d = rb.derivative(s, w, /*attitude_fixed=*/true);
  EXPECT_EQ(d.omega_dot_body_rad_s2, Eigen::Vector3d::Zero());
  EXPECT_EQ(d.quat_dot_wxyz, Eigen::Vector4d::Zero());
  // Thrust tilted forward with the nose down: accelerates along +x.
  EXPECT_GT(d.acc_world_m_s2.x(), 0.0);
}

TEST(RigidBody, RpyRoundTrip) {
  const Eigen::Vector3d rpy(0.3, -0.4, 2.5);
  EXPECT_TRUE(quat_to_rpy(rpy_to_quat(rpy)).isApprox(rpy, 1e-14));
  // Pitch positive = nose up: body x gets a +z world component.
  const Eigen::Vector3d nose = rpy_to_quat({0, 0.3, 0}) * Eigen::Vector3d::UnitX();
  EXPECT_LT(nose.z(), 0.0) << "z-y-x with y left: positive pitch about +y turns the nose down";
}

TEST(MotorBank, FirstOrderLagReaches63PercentAtTau) {
  RotorSpec r;
  r.motor_time_constant_s = 0.05;
  r.omega_min_rad_s = 0.0;
  r.omega_max_rad_s = 300.0;
  r.omega_hover_rad_s = 100.0;
  std::vector<RotorSpec> rotors{r};
  MotorBank m(rotors);
  const double cmd = 200.0;
  m.set_command(std::span<const double>(&cmd, 1));
  for (int i = 0; i < 50; ++i) m.advance(1e-3);
  EXPECT_NEAR((m.omega()[0] - 100.0) / 100.0, 1.0 - std::exp(-1.0), 1e-12);
  double mid = 0.0;
  m.omega_at(0.0, std::span<double>(&mid, 1));
  EXPECT_DOUBLE_EQ(mid, m.omega()[0]);
}

TEST(MotorBank, CommandsAreClampedToTheLimits) {
  RotorSpec r;
  r.motor_time_constant_s = 0.02;
  r.omega_min_rad_s = 20.0;
  r.omega_max_rad_s = 300.0;
  r.omega_hover_rad_s = 200.0;
  std::vector<RotorSpec> rotors{r};
  MotorBank m(rotors);
  const double too_fast = 1000.0;
  m.set_command(std::span<const double>(&too_fast, 1));
  EXPECT_EQ(m.command()[0], 300.0);
  for (int i = 0; i < 1000; ++i) m.advance(1e-3);
  EXPECT_LE(m.omega()[0], 300.0);
  EXPECT_NEAR(m.omega()[0], 300.0, 1e-9);
  const double negative = -5.0;
  m.set_command(std::span<const double>(&negative, 1));
  EXPECT_EQ(m.command()[0], 20.0);
}

}  // namespace
}  // namespace evtol::body
