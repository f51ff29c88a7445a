#include "evtol/record/run_summary.hpp"

#include <nlohmann/json.hpp>

#include "evtol/core/io.hpp"

namespace evtol::record {

std::string to_json(const RunSummary& s) {
  nlohmann::ordered_json j;
  j["completed"] = s.completed;
  j["stop_reason"] = s.stop_reason;
  j["duration_s"] = s.duration_s;
  j["final_position_error_m"] = s.final_position_error_m;
  j["max_cross_track_m"] = s.max_cross_track_m;
  j["max_altitude_overshoot_m"] = s.max_altitude_overshoot_m;
  auto phases = nlohmann::ordered_json::array();
  for (const auto& p : s.phases) {
    phases.push_back({{"name", p.name}, {"t_start_s", p.t_start_s}, {"t_end_s", p.t_end_s}});
  }
  j["phases"] = phases;
  j["saturation_steps"] = s.saturation_steps;
  j["steps"] = s.steps;
  j["wall_time_s"] = s.wall_time_s;
  j["real_time_factor"] = s.real_time_factor;
  j["vehicle"] = s.vehicle;
  j["controller"] = s.controller;
  j["aero_model"] = s.aero_model;
  j["scenario"] = s.scenario;
  return j.dump(2) + "\n";
}

void write_run_json(const std::filesystem::path& path, const RunSummary& s) {
  io::write_file_atomic(path, to_json(s));
}

}  // namespace evtol::record
