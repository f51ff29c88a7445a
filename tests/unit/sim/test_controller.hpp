#pragma once
// A small geometric tracking controller for engine tests (not a shipped controller): a speed-
// limited velocity command towards the active waypoint, v_d = k_p e (|v_d| <= v_max), and
// a = k_v (v_d − v) (|a| <= a_max); thrust vector f = a + g ẑ,
// attitude from f with yaw 0, attitude PD on the rotation error e_R = ½ vee(R_dᵀR − RᵀR_d)
// (Lee, Leok & McClamroch, CDC 2010, eq. 10–11). Waypoint switch at the route's threshold.
#include <Eigen/Geometry>
#include <algorithm>

#include "evtol/plugin/abi.h"

namespace evtol::test {

struct TestTracker {
  double mass_kg = 400.0;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity();
  double kp = 0.6, kv = 1.5, v_max = 3.0, a_max = 2.0, k_att = 16.0, k_rate = 7.0;
  int wp = 1;
  bool complete = false;

  void operator()(const evtol_state& s, const evtol_route_view* route, double /*dt*/,
                  evtol_command& out) {
    const Eigen::Vector3d p(s.pos_world_m), v(s.vel_world_m_s);
    Eigen::Vector3d target = p;
    if (route != nullptr && route->waypoint_count >= 2) {
      const int last = static_cast<int>(route->waypoint_count) - 1;
      Eigen::Vector3d w(route->waypoints_world_m + 3 * wp);
      if (!complete && (p - w).norm() < route->switch_threshold_m) {
        if (wp < last) {
          ++wp;
          w = Eigen::Vector3d(route->waypoints_world_m + 3 * wp);
        } else {
          complete = true;
        }
      }
      target = w;
    }
    Eigen::Vector3d v_d = kp * (target - p);
    if (v_d.norm() > v_max) v_d *= v_max / v_d.norm();
    Eigen::Vector3d a = kv * (v_d - v);
    if (a.norm() > a_max) a *= a_max / a.norm();
    const Eigen::Vector3d f = a + Eigen::Vector3d(0, 0, 9.80665);
    const Eigen::Quaterniond q(s.quat_world_from_body[0], s.quat_world_from_body[1],
                               s.quat_world_from_body[2], s.quat_world_from_body[3]);
    const Eigen::Matrix3d r = q.toRotationMatrix();
    const Eigen::Vector3d zd = f.normalized();
    const Eigen::Vector3d yd = zd.cross(Eigen::Vector3d::UnitX()).normalized();
    Eigen::Matrix3d rd;
    rd.col(0) = yd.cross(zd);
    rd.col(1) = yd;
    rd.col(2) = zd;
    const Eigen::Matrix3d e = 0.5 * (rd.transpose() * r - r.transpose() * rd);
    const Eigen::Vector3d e_r(e(2, 1), e(0, 2), e(1, 0));
    const Eigen::Vector3d omega(s.omega_body_rad_s);
    const Eigen::Vector3d m = inertia * (-k_att * e_r - k_rate * omega);
    out.mode = EVTOL_CMD_WRENCH;
    out.thrust_N = mass_kg * f.dot(r.col(2));
    for (int k = 0; k < 3; ++k) {
      out.moment_body_N_m[k] = m[k];
      out.target_world_m[k] = target[k];
      out.accel_target_world_m_s2[k] = a[k];
    }
    out.active_waypoint = route ? wp : -1;
    out.route_complete = complete ? 1 : 0;
  }
};

}  // namespace evtol::test
