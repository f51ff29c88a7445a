#pragma once
// A route as data: routes/<name>.yaml. Waypoints in the world frame (z up), metres.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "evtol/core/error.hpp"

namespace evtol::config {

struct Waypoint {
  Eigen::Vector3d position_world_m = Eigen::Vector3d::Zero();
  std::string phase;            ///< name of the phase flown TO this waypoint ("ascent", "forward", ...)
  double speed_hint_m_s = -1;   ///< cruise speed hint for the segment ending here; < 0: none
  double time_hint_s = -1;      ///< time hint for that segment; < 0: none
};

struct RouteConfig {
  std::filesystem::path file;
  std::string name;
  std::vector<Waypoint> waypoints;   ///< waypoint 0 is the start
  double switch_threshold_m = 0.3;   ///< paper §4.2: switch when |p_cg - W| < 0.3 m
};

RouteConfig load_route(const std::filesystem::path& file);
RouteConfig load_route(const std::filesystem::path& file, DiagnosticList& diags);

}  // namespace evtol::config
