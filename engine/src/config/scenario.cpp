// Loads and validates a scenario (scenarios/*.yaml or DIR/scenario.resolved.yaml), the vehicle
// and route it names, and builds the fully resolved input for reproducibility.
#include "evtol/config/scenario.hpp"

#include <set>

#include "config/internal.hpp"
#include "evtol/config/yaml_reader.hpp"
#include "evtol/core/log.hpp"

namespace evtol::config {
namespace fs = std::filesystem;

namespace {

/// `aero: cfd` with `params.rotors: resolved` (the blades in the grid; aero/factory.cpp reads
/// the rest of the params).
bool resolved_rotors(const AeroModelConfig& aero) {
  if (aero.type != "cfd") return false;
  const YAML::Node rotors = detail::parse_text(aero.params_yaml)["rotors"];
  return rotors && rotors.IsScalar() && rotors.Scalar() == "resolved";
}
using detail::fmt_num;

PluginRequest read_plugin(MapReader& m, const std::string& key_path) {
  PluginRequest req;
  req.key_path = key_path;
  req.params_yaml = "{}";
  req.where = m.where();
  req.params_where = m.where();
  if (!m.valid()) return req;
  if (m.required("type", req.type)) req.where = m.where("type");
  if (m.has("params")) {
    const std::string kind = m.kind_of("params");
    req.params_where = m.where("params");
    if (kind == "mapping") {
      req.params_yaml = m.dump("params");
    } else if (kind != "null") {
      m.error("params", "expected a mapping of plugin parameters (name: value), got a " + kind);
    }
  }
  m.accept("params");
  m.finish();
  return req;
}

YAML::Node plugin_node(const PluginRequest& p) {
  YAML::Node n;
  n["type"] = p.type;
  n["params"] = detail::parse_text(p.params_yaml);
  return n;
}

std::string abs_str(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

std::string build_resolved_yaml(const ScenarioConfig& s,
                                const std::vector<std::string>& overrides) {
  using detail::num;
  using detail::vec3;
  YAML::Node n;
  n["name"] = s.name;
  n["vehicle"] = abs_str(s.vehicle_file);
  if (!s.route_file.empty()) n["route"] = abs_str(s.route_file);
  YAML::Node paths(YAML::NodeType::Sequence);
  for (const auto& p : s.plugin_paths) paths.push_back(abs_str(p));
  n["plugin_paths"] = paths;
  n["controller"] = plugin_node(s.controller);
  YAML::Node aero;
  aero["type"] = s.aero.type;
  aero["params"] = detail::parse_text(s.aero.params_yaml);
  n["aero"] = aero;
  YAML::Node init;
  init["position_m"] = vec3(s.initial.pos_world_m);
  init["velocity_m_s"] = vec3(s.initial.vel_world_m_s);
  init["attitude_rpy_rad"] = vec3(s.initial.attitude_rpy_rad);
  init["omega_body_rad_s"] = vec3(s.initial.omega_body_rad_s);
  init["rotors_at_hover"] = s.initial.rotors_at_hover;
  n["initial"] = init;
  YAML::Node con;
  con["type"] = s.constraint.type;
  if (s.constraint.type == "fixed_attitude")
    con["attitude_rpy_rad"] = vec3(s.constraint.attitude_rpy_rad);
  if (s.constraint.type == "held") {
    con["release_s"] = num(s.constraint.release_s);
    con["rotor_ramp_s"] = num(s.constraint.rotor_ramp_s);
  }
  n["constraint"] = con;
  YAML::Node time;
  time["dt_s"] = num(s.time.dt_s);
  time["control_dt_s"] = num(s.time.control_dt_s);
  time["record_dt_s"] = num(s.time.record_dt_s);
  time["t_end_s"] = num(s.time.t_end_s);
  n["time"] = time;
  YAML::Node stop;
  stop["on_route_complete"] = s.stop.on_route_complete;
  stop["settle_time_s"] = num(s.stop.settle_time_s);
  if (s.stop.on_stopped) {
    stop["on_stopped"] = true;
    stop["stopped_speed_m_s"] = num(s.stop.stopped_speed_m_s);
  }
  n["stop"] = stop;
  YAML::Node metrics(YAML::NodeType::Sequence);
  for (const auto& m : s.metrics) metrics.push_back(plugin_node(m));
  n["metrics"] = metrics;
  YAML::Node out;
  out["timeseries"] = s.output.timeseries;
  out["timeseries_digits"] = s.output.timeseries_digits;
  out["report"] = s.output.report;
  out["plots"] = s.output.plots;
  n["output"] = out;
  YAML::Node resolved;
  resolved["vehicle"] = detail::emit_vehicle(s.vehicle);
  if (s.route) resolved["route"] = detail::emit_route(*s.route);
  n["resolved"] = resolved;

  YAML::Emitter e;
  e << YAML::Comment("Fully resolved input of scenario " + abs_str(s.file) +
                     " (absolute paths; vehicle and route inlined under `resolved:`).");
  e << YAML::Newline;
  std::string applied;
  for (const auto& o : overrides) applied += " --set " + o;
  if (!applied.empty()) {
    e << YAML::Comment("Overrides applied:" + applied);
    e << YAML::Newline;
  }
  e << YAML::Comment("Reproduce with: evtolsim run <this file> --out DIR");
  e << YAML::Newline << n;
  return std::string(e.c_str()) + "\n";
}

}  // namespace

ScenarioConfig load_scenario(const fs::path& file, const std::vector<std::string>& overrides,
                             DiagnosticList& diags) {
  ScenarioConfig s;
  s.file = file;
  const std::size_t errors_before = diags.size();
  std::optional<YamlDocument> doc;
  try {
    doc.emplace(YamlDocument::load_file(file));
  } catch (const ConfigError& e) {
    for (const auto& d : e.diagnostics()) diags.add(d);
    return s;
  }
  for (const auto& o : overrides) {
    try {
      doc->set(o);
    } catch (const ConfigError& e) {
      for (const auto& d : e.diagnostics()) diags.add(d);
    }
  }
  MapReader r = doc->root_map(diags);
  if (!r.valid()) return s;

  // A DIR/scenario.resolved.yaml carries its vehicle and route inline.
  std::optional<MapReader> resolved = r.optional_map("resolved");
  const bool is_resolved = resolved.has_value();

  r.required("name", s.name);
  const bool vehicle_named = r.required_path("vehicle", s.vehicle_file, !is_resolved);
  const bool route_named = r.optional_path("route", s.route_file, !is_resolved);
  if (is_resolved) {
    if (resolved->valid()) {
      MapReader vr = resolved->map("vehicle");
      s.vehicle = detail::read_vehicle(vr, s.vehicle_file);
      if (r.has("route")) {
        MapReader rr = resolved->map("route");
        s.route = detail::read_route(rr, s.route_file);
      } else if (resolved->has("route")) {
        resolved->error("route", "an inline route needs the scenario's 'route' key too");
      }
      resolved->accept("route");
      resolved->finish();
    }
  } else {
    if (vehicle_named) s.vehicle = load_vehicle(s.vehicle_file, diags);
    if (route_named) s.route = load_route(s.route_file, diags);
  }

  std::vector<std::string> plugin_paths;
  if (r.optional("plugin_paths", plugin_paths)) {
    for (const auto& p : plugin_paths) {
      fs::path dir(p);
      if (dir.is_relative()) dir = r.base_dir() / dir;
      dir = dir.lexically_normal();
      std::error_code ec;
      if (!fs::is_directory(dir, ec))
        r.error("plugin_paths", "plugin folder not found: '" + dir.string() + "'");
      else
        s.plugin_paths.push_back(dir);
    }
  }

  MapReader controller = r.map("controller");
  s.controller = read_plugin(controller, "controller");

  // Velocity scheduling (paper §5.1): the map is data for the controller, merged into its params.
  fs::path schedule_file;
  if (r.optional_path("velocity_schedule", schedule_file, true)) {
    try {
      s.velocity_schedule = load_velocity_schedule(schedule_file);
    } catch (const ConfigError& e) {
      for (const auto& d : e.diagnostics()) diags.add(d);
    }
    if (s.velocity_schedule) {
      YAML::Node params = detail::parse_text(s.controller.params_yaml);
      static const char* const keys[] = {"schedule_pitch_deg", "schedule_speed_m_s",
                                         "schedule_accel_m_s2"};
      bool clash = false;
      for (const char* k : keys) {
        if (params[k]) {
          r.error("velocity_schedule",
                  std::string("the controller's params already give '") + k +
                      "'; name the map once (velocity_schedule or the params)");
          clash = true;
        }
      }
      if (!clash) {
        auto list = [](const std::vector<double>& v) {
          YAML::Node n(YAML::NodeType::Sequence);
          for (double x : v) n.push_back(detail::num(x));
          n.SetStyle(YAML::EmitterStyle::Flow);
          return n;
        };
        params[keys[0]] = list(s.velocity_schedule->pitch_deg);
        params[keys[1]] = list(s.velocity_schedule->speed_m_s);
        params[keys[2]] = list(s.velocity_schedule->accel_m_s2);
        YAML::Emitter e;
        e << YAML::Flow << params;
        s.controller.params_yaml = e.c_str();
      }
    }
  }

  if (auto aero = r.optional_map("aero")) {
    s.aero.where = aero->where();
    // Only the name is checked here; `run` says whether that model is available yet.
    aero->required_enum("type", s.aero.type, {"rpm", "bemt", "cfd"});
    if (aero->has("params")) {
      const std::string kind = aero->kind_of("params");
      if (kind == "mapping")
        s.aero.params_yaml = aero->dump("params");
      else if (kind != "null")
        aero->error("params", "expected a mapping of aerodynamic-model parameters, got a " + kind);
    }
    aero->accept("params");
    aero->finish();
  } else {
    s.aero.where = r.where();
  }

  if (auto init = r.optional_map("initial")) {
    init->optional("position_m", s.initial.pos_world_m);
    init->optional("velocity_m_s", s.initial.vel_world_m_s);
    init->optional("attitude_rpy_rad", s.initial.attitude_rpy_rad);
    init->optional("omega_body_rad_s", s.initial.omega_body_rad_s);
    init->optional("rotors_at_hover", s.initial.rotors_at_hover);
    init->finish();
  }

  if (auto con = r.optional_map("constraint")) {
    con->required_enum("type", s.constraint.type, {"none", "fixed_attitude", "held"});
    if (s.constraint.type == "held") {
      con->required("release_s", s.constraint.release_s, Range::non_negative());
      con->optional("rotor_ramp_s", s.constraint.rotor_ramp_s, Range::non_negative());
    } else {
      for (const char* key : {"release_s", "rotor_ramp_s"})
        if (con->has(key)) {
          con->accept(key);
          con->error(key, std::string("only a constraint of type held takes ") + key);
        }
    }
    if (s.constraint.type == "fixed_attitude") {
      con->required("attitude_rpy_rad", s.constraint.attitude_rpy_rad);
    } else if (con->has("attitude_rpy_rad")) {
      con->accept("attitude_rpy_rad");
      con->error("attitude_rpy_rad", "only a constraint of type fixed_attitude takes an attitude");
    }
    con->finish();
  }

  // time.rotor_deg_per_step: the physical step as degrees of the fastest rotor's turn at its
  // hover speed (resolved rotors; docs/coupling.md), written back as dt_s.
  double omega_max = 0.0;
  for (const auto& rotor : s.vehicle.rotors)
    omega_max = std::max(omega_max, rotor.omega_hover_rad_s);
  auto step_of_degrees = [&](double deg) { return deg * (3.141592653589793 / 180.0) / omega_max; };
  // Resolved blades without a step given take the sweep's step, not dt_s's 1 ms (11.6° of the
  // Octorotor's rotor, outside the sweep).
  const bool step_default_in_degrees = resolved_rotors(s.aero) && omega_max > 0.0;
  if (auto time = r.optional_map("time")) {
    bool dt_ok = time->optional("dt_s", s.time.dt_s, Range::positive()) || !time->has("dt_s");
    if (step_default_in_degrees && !time->has("dt_s") && !time->has("rotor_deg_per_step"))
      s.time.dt_s = step_of_degrees(TimeConfig::kResolvedRotorDegPerStep);
    if (time->has("rotor_deg_per_step")) {
      double deg = 0.0;
      if (time->optional("rotor_deg_per_step", deg, Range::positive())) {
        if (time->has("dt_s")) {
          time->error("rotor_deg_per_step", "give either dt_s or rotor_deg_per_step, not both");
        } else if (!(omega_max > 0.0)) {
          time->error("rotor_deg_per_step",
                      "the vehicle has no rotor with a hover speed (omega_hover_rad_s > 0) to "
                      "take the degrees of");
        } else {
          s.time.dt_s = step_of_degrees(deg);
          dt_ok = true;
        }
      }
    }
    time->optional("control_dt_s", s.time.control_dt_s, Range::non_negative());
    const bool rec_ok = time->optional("record_dt_s", s.time.record_dt_s, Range::positive());
    time->optional("t_end_s", s.time.t_end_s, Range::positive());
    if (dt_ok && (rec_ok || !time->has("record_dt_s")) && s.time.record_dt_s < s.time.dt_s) {
      time->error(time->has("record_dt_s") ? "record_dt_s" : "dt_s",
                  "record_dt_s (" + fmt_num(s.time.record_dt_s) + " s) must be >= dt_s (" +
                      fmt_num(s.time.dt_s) + " s): samples are taken at physics steps");
    }
    if (dt_ok && s.time.control_dt_s > 0 && s.time.control_dt_s < s.time.dt_s) {
      time->error("control_dt_s", "control_dt_s (" + fmt_num(s.time.control_dt_s) +
                                      " s) must be 0 (every step) or >= dt_s (" +
                                      fmt_num(s.time.dt_s) + " s)");
    }
    time->finish();
  } else if (step_default_in_degrees) {
    s.time.dt_s = step_of_degrees(TimeConfig::kResolvedRotorDegPerStep);
  }

  s.stop.on_route_complete = s.route.has_value() || (is_resolved && r.has("route"));
  if (auto stop = r.optional_map("stop")) {
    if (stop->optional("on_route_complete", s.stop.on_route_complete) && s.stop.on_route_complete &&
        !r.has("route")) {
      stop->error("on_route_complete",
                  "on_route_complete is true but the scenario names no route; add route: or set "
                  "on_route_complete: false");
    }
    stop->optional("settle_time_s", s.stop.settle_time_s, Range::non_negative());
    const bool speed_given =
        stop->optional("stopped_speed_m_s", s.stop.stopped_speed_m_s, Range::non_negative());
    if (stop->optional("on_stopped", s.stop.on_stopped) && s.stop.on_stopped) {
      const double v0 = s.initial.vel_world_m_s.norm();
      if (!(v0 > 0.0)) {
        stop->error("on_stopped",
                    "on_stopped ends the run when the vehicle has stopped moving along its "
                    "initial direction of travel, but initial.velocity_m_s is zero; give the "
                    "maneuver's entry speed (e.g. [13.8889, 0, 0] for 50 km/h along x)");
      } else if (s.stop.stopped_speed_m_s >= v0) {
        stop->error(speed_given ? "stopped_speed_m_s" : "on_stopped",
                    "stopped_speed_m_s (" + fmt_num(s.stop.stopped_speed_m_s) +
                        " m/s) must be below the initial speed |initial.velocity_m_s| = " +
                        fmt_num(v0) + " m/s, or the run would stop at once");
      }
    } else if (speed_given && stop->has("stopped_speed_m_s")) {
      stop->error("stopped_speed_m_s", "stopped_speed_m_s needs on_stopped: true");
    }
    stop->finish();
  }

  std::vector<MapReader> metrics = r.list_of_maps("metrics", false);
  for (std::size_t i = 0; i < metrics.size(); ++i)
    s.metrics.push_back(read_plugin(metrics[i], "metrics[" + std::to_string(i) + "]"));

  if (auto out = r.optional_map("output")) {
    out->optional("timeseries", s.output.timeseries);
    out->optional("timeseries_digits", s.output.timeseries_digits, Range::closed(3, 17));
    out->optional("report", s.output.report);
    out->optional("plots", s.output.plots);
    out->finish();
  }
  r.finish();

  if (diags.size() == errors_before) s.resolved_yaml = build_resolved_yaml(s, overrides);
  return s;
}

ScenarioConfig load_scenario(const fs::path& file, const std::vector<std::string>& overrides) {
  DiagnosticList diags;
  ScenarioConfig s = load_scenario(file, overrides, diags);
  diags.throw_if_any();
  return s;
}

std::string detect_input_kind(const fs::path& file) {
  try {
    const YamlDocument doc = YamlDocument::load_file(file);
    DiagnosticList ignored;
    const MapReader r = doc.root_map(ignored);
    if (!r.valid()) return "";
    if (r.has("controller") || r.has("vehicle") || r.has("resolved")) return "scenario";
    if (r.has("waypoints")) return "route";
    if (r.has("rotors") || r.has("mass_kg") || r.has("inertia_kg_m2")) return "vehicle";
    if (r.has("flow") || r.has("mesh")) return "flow_case";
  } catch (const ConfigError&) {
    return "";
  }
  return "";
}

}  // namespace evtol::config
