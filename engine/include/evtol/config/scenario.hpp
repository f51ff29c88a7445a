#pragma once
// A scenario: what to fly, how, and what to measure. scenarios/*.yaml.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "evtol/config/route.hpp"
#include "evtol/config/vehicle.hpp"
#include "evtol/config/velocity_schedule.hpp"
#include "evtol/core/error.hpp"

namespace evtol::config {

/// A plugin instance request: `type` is the registry name; params stay as YAML text so the
/// plugin registry can validate them against the plugin's declared schema with locations.
struct PluginRequest {
  std::string type;
  std::string params_yaml;       ///< YAML mapping text ("{}" if none)
  SourceLocation where;          ///< of the `type:` value
  SourceLocation params_where;   ///< of the params mapping
  std::string key_path;          ///< "controller" or "metrics[2]"
};

struct InitialState {
  Eigen::Vector3d pos_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel_world_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d attitude_rpy_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_body_rad_s = Eigen::Vector3d::Zero();
  bool rotors_at_hover = true;   ///< start rotors at hover speed (trimmed)
};

/// Optional kinematic constraint for the paper's basic maneuvers (Section 5.1).
struct ConstraintConfig {
  std::string type = "none";     ///< "none" | "fixed_attitude" | "held"
  Eigen::Vector3d attitude_rpy_rad = Eigen::Vector3d::Zero();
  /// held (docs/coupling.md "Start"): the body stays at its initial pose at rest until
  /// release_s while the rotor commands ramp linearly from omega_min to omega_hover over
  /// rotor_ramp_s; the controller is not called while held and is reset at the release.
  double release_s = 0.0;
  double rotor_ramp_s = 0.0;
};

struct AeroModelConfig {
  std::string type = "rpm";      ///< "rpm" (control model) | "bemt" | "cfd"
  std::string params_yaml = "{}";
  SourceLocation where;
};

struct TimeConfig {
  /// Default physical step of `aero: cfd` with `rotors: resolved`, in degrees of the fastest
  /// rotor's turn at hover speed, when the scenario gives neither dt_s nor rotor_deg_per_step:
  /// the step kept by the time-step sweep (docs/validation/rotor-time-step.md).
  static constexpr double kResolvedRotorDegPerStep = 1.5;
  double dt_s = 1e-3;            ///< physical (rigid-body) step
  double control_dt_s = 0.0;     ///< controller period; 0 = every step
  double record_dt_s = 0.002;    ///< time-series period (>= 500 Hz for ride comfort)
  double t_end_s = 60.0;         ///< time limit
};

struct StopConfig {
  bool on_route_complete = true; ///< stop when the last waypoint is reached...
  double settle_time_s = 2.0;    ///< ...and after this much more time
  /// Braking maneuvers: stop once the velocity along the initial direction of travel
  /// (initial.velocity_m_s, must be nonzero) has fallen to `stopped_speed_m_s`.
  bool on_stopped = false;
  double stopped_speed_m_s = 0.0;
};

struct OutputConfig {
  bool timeseries = true;
  /// Significant digits of the numbers in timeseries.csv (t is always written exactly);
  /// 17 = shortest exact round trip. 9 keeps 1e-9 relative, about 10 µm at 10 km.
  int timeseries_digits = 9;
  bool report = true;
  bool plots = true;
};

struct ScenarioConfig {
  std::filesystem::path file;
  std::string name;
  std::filesystem::path vehicle_file;
  std::filesystem::path route_file;      ///< may be empty for maneuvers without a route
  VehicleConfig vehicle;
  std::optional<RouteConfig> route;
  PluginRequest controller;
  AeroModelConfig aero;
  InitialState initial;
  ConstraintConfig constraint;
  TimeConfig time;
  StopConfig stop;
  std::vector<PluginRequest> metrics;
  OutputConfig output;
  std::vector<std::filesystem::path> plugin_paths;  ///< resolved against the scenario file
  /// `velocity_schedule: FILE` (paper §5.1): the pitch → acceleration map, also merged into the
  /// controller's params as schedule_pitch_deg / schedule_speed_m_s / schedule_accel_m_s2.
  std::optional<VelocitySchedule> velocity_schedule;
  std::string resolved_yaml;             ///< the fully resolved input, for DIR/scenario.resolved.yaml
};

/// Loads a scenario, its vehicle and route; applies `overrides` ("a.b=value") first.
ScenarioConfig load_scenario(const std::filesystem::path& file,
                             const std::vector<std::string>& overrides = {});
ScenarioConfig load_scenario(const std::filesystem::path& file,
                             const std::vector<std::string>& overrides, DiagnosticList& diags);

/// What kind of file this is (by its keys): "vehicle", "route", "scenario", "flow_case" or "".
std::string detect_input_kind(const std::filesystem::path& file);

}  // namespace evtol::config
