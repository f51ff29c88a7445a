#pragma once
// DIR/run.json: the run's summary (written atomically).
#include <filesystem>
#include <string>
#include <vector>

namespace evtol::record {

struct PhaseSpan {
  std::string name;  ///< ascent, forward_acceleration, deceleration, descent, or a segment name
  double t_start_s = 0.0;
  double t_end_s = 0.0;
};

struct RunSummary {
  bool completed = false;              ///< route completed (controller's route_complete flag)
  std::string stop_reason;             ///< "route_complete", "time_limit", "diverged", "error"
  double duration_s = 0.0;             ///< simulated time
  double final_position_error_m = 0.0; ///< |p_cg − last waypoint| at the end
  double max_cross_track_m = 0.0;      ///< max distance from the current route segment (line)
  double max_altitude_overshoot_m = 0.0;  ///< max height above the highest of the segment's endpoints
  std::vector<PhaseSpan> phases;
  long long saturation_steps = 0;      ///< control steps where the mixer saturated
  long long steps = 0;                 ///< physical steps
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;       ///< duration_s / wall_time_s
  std::string vehicle, controller, scenario, aero_model;
};

std::string to_json(const RunSummary& s);
void write_run_json(const std::filesystem::path& path, const RunSummary& s);

}  // namespace evtol::record
