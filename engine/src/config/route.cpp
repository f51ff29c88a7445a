// Loads and validates routes/<name>.yaml (schema: docs/input-files.md).
#include "evtol/config/route.hpp"

#include "config/internal.hpp"
#include "evtol/config/yaml_reader.hpp"
#include "evtol/core/log.hpp"

namespace evtol::config {
namespace fs = std::filesystem;

namespace detail {

RouteConfig read_route(MapReader& r, const fs::path& file) {
  RouteConfig route;
  route.file = file;
  if (!r.valid()) return route;
  r.required("name", route.name);
  // Paper §4.2: the tracker moves on once |p_cg - W| < 0.3 m (the default).
  r.optional("switch_threshold_m", route.switch_threshold_m, Range::positive());
  std::vector<MapReader> wps = r.list_of_maps("waypoints", true);
  for (std::size_t i = 0; i < wps.size(); ++i) {
    MapReader& w = wps[i];
    Waypoint wp;
    if (!w.valid()) {
      route.waypoints.push_back(wp);
      continue;
    }
    const bool pos_ok = w.required("position_m", wp.position_world_m);
    w.optional("phase", wp.phase);
    w.optional("speed_hint_m_s", wp.speed_hint_m_s, Range::positive());
    w.optional("time_hint_s", wp.time_hint_s, Range::positive());
    if (i == 0) {
      for (const char* k : {"phase", "speed_hint_m_s", "time_hint_s"}) {
        if (w.has(k))
          w.error(k, std::string("the start waypoint ends no segment, so it takes no '") + k +
                         "'; give it on the waypoint the segment flies to");
      }
    } else if (wp.phase.empty()) {
      wp.phase = "segment_" + std::to_string(i);
    }
    if (i > 0 && pos_ok && wps[i - 1].valid() && wps[i - 1].has("position_m")) {
      const double len = (wp.position_world_m - route.waypoints[i - 1].position_world_m).norm();
      if (!(len > 1e-9)) {
        w.error("position_m", "zero-length segment: waypoint " + std::to_string(i) +
                                  " is at the same position as waypoint " + std::to_string(i - 1) +
                                  " " + fmt_vec(wp.position_world_m));
      }
    }
    w.finish();
    route.waypoints.push_back(wp);
  }
  if (r.has("waypoints") && r.kind_of("waypoints") == "sequence" && route.waypoints.size() < 2) {
    r.error("waypoints", "a route needs at least 2 waypoints (a start and a target), got " +
                             std::to_string(route.waypoints.size()));
  }
  r.finish();
  return route;
}

YAML::Node emit_route(const RouteConfig& route) {
  YAML::Node n;
  n["name"] = route.name;
  n["switch_threshold_m"] = num(route.switch_threshold_m);
  YAML::Node list(YAML::NodeType::Sequence);
  for (std::size_t i = 0; i < route.waypoints.size(); ++i) {
    const Waypoint& wp = route.waypoints[i];
    YAML::Node w;
    w["position_m"] = vec3(wp.position_world_m);
    if (i > 0) {
      w["phase"] = wp.phase;
      if (wp.speed_hint_m_s > 0) w["speed_hint_m_s"] = num(wp.speed_hint_m_s);
      if (wp.time_hint_s > 0) w["time_hint_s"] = num(wp.time_hint_s);
    }
    w.SetStyle(YAML::EmitterStyle::Flow);
    list.push_back(w);
  }
  n["waypoints"] = list;
  return n;
}

}  // namespace detail

RouteConfig load_route(const fs::path& file, DiagnosticList& diags) {
  return load_root_map<RouteConfig>(file, diags, [&](MapReader& r) { return detail::read_route(r, file); });
}

RouteConfig load_route(const fs::path& file) {
  return load_root_map_or_throw<RouteConfig>(file, [&](MapReader& r) { return detail::read_route(r, file); });
}

}  // namespace evtol::config
