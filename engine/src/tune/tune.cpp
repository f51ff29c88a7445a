// Ziegler–Nichols tuning on the control model (see tune.hpp for the procedure).
#include "evtol/tune/tune.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "evtol/core/error.hpp"
#include "evtol/core/io.hpp"
#include "evtol/core/log.hpp"
#include "evtol/sim/controller.hpp"
#include "evtol/sim/simulation.hpp"

namespace evtol::tune {
namespace {

/// One controller gain: a real or one component of a vec3 parameter.
struct GainRef {
  std::string key;
  int component = -1;  ///< -1: real parameter
};

/// A loop of the cascade and how to excite and measure it.
struct LoopSpec {
  std::string name;    ///< also the controller's step_loop value
  bool pid = true;     ///< PID loop (ZN PID rule) or P loop (ZN P rule)
  GainRef kp, ki, kd;  ///< ki/kd unused for P loops
  double step_size;    ///< rad/s, rad, m/s or m
  double duration_s;   ///< of one experiment after the step
  double k_start;      ///< first gain of the bracket search
};

std::vector<LoopSpec> loops_for_axis(const std::string& axis) {
  auto vec = [](const char* k, int c) { return GainRef{k, c}; };
  auto real = [](const char* k) { return GainRef{k, -1}; };
  if (axis == "roll" || axis == "pitch" || axis == "yaw") {
    const int c = axis == "roll" ? 0 : axis == "pitch" ? 1 : 2;
    return {LoopSpec{axis + "_rate", true, vec("kp_rate", c), vec("ki_rate", c), vec("kd_rate", c),
                     0.002, 3.0, 1.0},
            LoopSpec{axis, false, vec("kp_att", c), {}, {}, 0.005, 4.0, 0.25}};
  }
  if (axis == "z")
    return {
        LoopSpec{"vz", true, real("kp_vel_z"), real("ki_vel_z"), real("kd_vel_z"), 0.01, 6.0, 0.25},
        LoopSpec{"z", false, real("kp_pos_z"), {}, {}, 0.02, 12.0, 0.1}};
  if (axis == "x")
    return {LoopSpec{"vx", true, real("kp_vel_xy"), real("ki_vel_xy"), real("kd_vel_xy"), 0.01,
                     10.0, 0.1},
            LoopSpec{"x", false, real("kp_pos_xy"), {}, {}, 0.02, 20.0, 0.05}};
  throw ConfigError(SourceLocation{}, "--axes",
                    "unknown axis '" + axis + "': expected roll, pitch, yaw, z or x");
}

/// Current parameter values (by key: a scalar or three components).
using ParamMap = std::map<std::string, std::vector<double>>;

double get(const ParamMap& p, const GainRef& g) {
  const auto& v = p.at(g.key);
  return g.component < 0 ? v.at(0) : v.at(static_cast<std::size_t>(g.component));
}
void set(ParamMap& p, const GainRef& g, double value) {
  auto& v = p[g.key];
  if (g.component < 0) {
    v.assign(1, value);
  } else {
    if (v.size() < 3) v.resize(3, 0.0);
    v[static_cast<std::size_t>(g.component)] = value;
  }
}

std::string fmt_number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}
std::string flow_value(const std::vector<double>& v) {
  if (v.size() == 1) return fmt_number(v[0]);
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt_number(v[i]);
  return out + "]";
}

class Tuner {
 public:
  Tuner(const config::ScenarioConfig& scenario, const plugin::Registry& registry,
        const TuneOptions& options)
      : base_(scenario), registry_(registry), opt_(options) {
    const plugin::PluginInfo& info = registry_.require(EVTOL_KIND_CONTROLLER, scenario.controller);
    bool has_step = false;
    for (const auto& p : info.params())
      if (std::string(p.key) == "step_loop") has_step = true;
    if (!has_step)
      throw ConfigError(scenario.controller.where, "controller.type",
                        "controller '" + info.name +
                            "' does not declare the step-test parameters (mode: step, step_loop, "
                            "step_size, step_time_s) that `evtolsim tune` needs; pid_lookahead "
                            "and jerk_limited do");
    // Start from the resolved parameters (plugin defaults < vehicle defaults < scenario).
    plugin::ParamDefaults defaults;
    const auto it = scenario.vehicle.controller_defaults_yaml.find(info.name);
    if (it != scenario.vehicle.controller_defaults_yaml.end())
      defaults = {it->second, scenario.vehicle.file};
    const auto resolved = registry_.resolve_params(info, scenario.controller, defaults);
    const YAML::Node node = YAML::Load(resolved->to_yaml());
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (kv.second.IsSequence() && kv.second.size() == 3) {
        params_[key] = {kv.second[0].as<double>(), kv.second[1].as<double>(),
                        kv.second[2].as<double>()};
      } else if (kv.second.IsScalar()) {
        try {
          params_[key] = {kv.second.as<double>()};
        } catch (const YAML::Exception&) {
          // strings and booleans are not gains
        }
      }
    }
    controller_ = info.name;
    // Experiments hover well clear of any ground at the scenario's start point.
    base_.route.reset();
    base_.route_file.clear();
    base_.stop.on_route_complete = false;
    base_.constraint.type = "none";
    base_.metrics.clear();
    base_.output.timeseries = base_.output.report = base_.output.plots = false;
    base_.initial.pos_world_m.z() = std::max(base_.initial.pos_world_m.z(), 50.0);
    base_.initial.vel_world_m_s.setZero();
    base_.initial.attitude_rpy_rad.setZero();
    base_.initial.omega_body_rad_s.setZero();
    base_.initial.rotors_at_hover = true;
  }

  TuneResult run() {
    TuneResult result;
    result.controller = controller_;
    std::vector<std::string> order;
    for (const char* a : {"roll", "pitch", "yaw", "z", "x"})
      if (std::find(opt_.axes.begin(), opt_.axes.end(), a) != opt_.axes.end()) order.push_back(a);
    for (const auto& a : opt_.axes) loops_for_axis(a);  // rejects unknown names
    for (const auto& axis : order)
      for (const LoopSpec& loop : loops_for_axis(axis)) result.loops.push_back(tune_loop(loop));
    for (const auto& [key, value] : params_)
      if (touched_.count(key)) result.gains_yaml[key] = flow_value(value);
    return result;
  }

 private:
  /// One step experiment with the given parameter set; returns the analysed response.
  StepAnalysis experiment(const LoopSpec& loop, const ParamMap& params, bool* diverged) {
    ++sims_;
    const double t_step_s = 0.2;
    std::string yaml = "{mode: step, step_loop: " + loop.name +
                       ", step_size: " + fmt_number(loop.step_size) +
                       ", step_time_s: " + fmt_number(t_step_s) +
                       // Experiments stay linear: the step is small and the loop's own output
                       // limits are opened (the mixer's rotor limits still apply).
                       ", alpha_max_rad_s2: [1000, 1000, 1000], rate_max_rad_s: [20, 20, 20]"
                       ", a_max_xy_m_s2: 50, a_max_up_m_s2: 50, a_max_down_m_s2: 9"
                       ", tilt_max_rad: 1.2";
    for (const auto& [key, value] : params)
      if (key.rfind("k", 0) == 0) yaml += ", " + key + ": " + flow_value(value);
    yaml += "}";
    config::ScenarioConfig cfg = base_;
    cfg.controller.params_yaml = yaml;
    cfg.time.t_end_s = t_step_s + loop.duration_s;
    auto controller =
        sim::make_instance_controller(registry_.create_controller(cfg.controller, cfg.vehicle));
    t_.clear();
    y_.clear();
    const std::size_t n = static_cast<std::size_t>(cfg.time.t_end_s / cfg.time.dt_s) + 16;
    t_.reserve(n);
    y_.reserve(n);
    const Eigen::Vector3d p0 = cfg.initial.pos_world_m;
    const std::string& name = loop.name;
    sim::SimulationOptions so;
    so.on_step = [&](const sim::StepView& v) {
      double y = 0.0;
      const auto& s = v.state;
      if (name == "roll_rate")
        y = s.omega_body_rad_s.x();
      else if (name == "pitch_rate")
        y = s.omega_body_rad_s.y();
      else if (name == "yaw_rate")
        y = s.omega_body_rad_s.z();
      else if (name == "vz")
        y = s.vel_world_m_s.z();
      else if (name == "vx")
        y = s.vel_world_m_s.x();
      else if (name == "z")
        y = s.pos_world_m.z() - p0.z();
      else if (name == "x")
        y = s.pos_world_m.x() - p0.x();
      else {
        const Eigen::Matrix3d r = s.quat_world_from_body.toRotationMatrix();
        if (name == "roll")
          y = std::atan2(r(2, 1), r(2, 2));
        else if (name == "pitch")
          y = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
        else
          y = std::atan2(r(1, 0), r(0, 0));
      }
      t_.push_back(v.time_s);
      y_.push_back(y);
    };
    *diverged = false;
    try {
      sim::Simulation simulation(cfg, std::move(controller), std::move(so));
      simulation.run();
    } catch (const PhysicsError&) {
      *diverged = true;
    }
    StepAnalysis a = analyze_step(t_, y_, loop.step_size, t_step_s);
    if (*diverged) a.growth = std::max(a.growth, 10.0);
    return a;
  }

  bool unstable(const LoopSpec& loop, double k, double* period_s) {
    ParamMap p = params_;
    set(p, loop.kp, k);
    if (loop.pid) {
      set(p, loop.ki, 0.0);
      set(p, loop.kd, 0.0);
    }
    bool diverged = false;
    const StepAnalysis a = experiment(loop, p, &diverged);
    if (period_s && a.period_s > 0.0) *period_s = a.period_s;
    return diverged || a.growth >= 1.0;
  }

  LoopResult tune_loop(const LoopSpec& loop) {
    auto log = evtol::log::get("tune");
    sims_ = 0;
    LoopResult r;
    r.loop = loop.name;
    r.gain_key =
        loop.kp.key +
        (loop.kp.component >= 0 ? "[" + std::to_string(loop.kp.component) + "]" : std::string());
    // Bracket: double the P-only gain until the step response no longer decays.
    double k_lo = 0.0, k_hi = loop.k_start, period = 0.0;
    while (k_hi <= opt_.k_max && !unstable(loop, k_hi, &period)) {
      k_lo = k_hi;
      k_hi *= 2.0;
    }
    if (k_hi > opt_.k_max) {
      // No ultimate gain below the bound: keep the current gains, report it.
      r.has_ultimate = false;
      log->warn("{}: no sustained oscillation up to K = {} — gains left unchanged", loop.name,
                opt_.k_max);
    } else {
      // Bisection on log K for the growth = 1 boundary (to 2 %).
      if (k_lo <= 0.0) k_lo = k_hi / 64.0;
      while (k_hi / k_lo > 1.02) {
        const double mid = std::sqrt(k_lo * k_hi);
        double per = 0.0;
        if (unstable(loop, mid, &per)) {
          k_hi = mid;
          if (per > 0.0) period = per;
        } else {
          k_lo = mid;
        }
      }
      r.has_ultimate = period > 0.0;
      r.k_u = k_hi;
      r.t_u_s = period;
      // Ziegler–Nichols seed (classic PID: Kp = 0.6 Ku, Ti = Tu/2, Td = Tu/8; P: Kp = 0.5 Ku).
      if (loop.pid && period > 0.0) {
        const double kp = 0.6 * r.k_u;
        set(params_, loop.kp, kp);
        set(params_, loop.ki, kp / (0.5 * period));
        set(params_, loop.kd, kp * period / 8.0);
      } else {
        set(params_, loop.kp, 0.5 * r.k_u);
      }
    }
    touched_.insert(loop.kp.key);
    if (loop.pid) {
      touched_.insert(loop.ki.key);
      touched_.insert(loop.kd.key);
    }
    // Refinement: until the step overshoots by less than the limit.
    bool diverged = false;
    StepAnalysis a = experiment(loop, params_, &diverged);
    while ((diverged || a.overshoot >= opt_.overshoot_limit) &&
           r.refinements < opt_.max_refinements) {
      ++r.refinements;
      // PID loops: the integral causes most overshoot, so K_i is halved first (6 rounds), then
      // K_p and K_i shrink together (K_d kept: its share grows). P loops: K_p × 0.8.
      if (loop.pid && r.refinements <= 6) {
        set(params_, loop.ki, 0.5 * get(params_, loop.ki));
      } else {
        set(params_, loop.kp, 0.8 * get(params_, loop.kp));
        if (loop.pid) set(params_, loop.ki, 0.8 * get(params_, loop.ki));
      }
      a = experiment(loop, params_, &diverged);
    }
    r.kp = get(params_, loop.kp);
    if (loop.pid) {
      r.ki = get(params_, loop.ki);
      r.kd = get(params_, loop.kd);
    }
    r.overshoot = a.overshoot;
    r.rise_time_s = a.rise_time_s;
    r.simulations = sims_;
    log->info(
        "{}: K_u = {:.4g}, T_u = {:.4g} s -> kp {:.4g} ki {:.4g} kd {:.4g}, overshoot "
        "{:.2f} % after {} refinements ({} runs)",
        loop.name, r.k_u, r.t_u_s, r.kp, r.ki, r.kd, 100.0 * r.overshoot, r.refinements,
        r.simulations);
    return r;
  }

  config::ScenarioConfig base_;
  const plugin::Registry& registry_;
  TuneOptions opt_;
  std::string controller_;
  ParamMap params_;
  std::set<std::string> touched_;
  std::vector<double> t_, y_;
  int sims_ = 0;
};

}  // namespace

std::string TuneResult::gains_flow_yaml() const {
  std::string out = "{";
  bool first = true;
  for (const auto& [k, v] : gains_yaml) {
    out += (first ? "" : ", ") + k + ": " + v;
    first = false;
  }
  return out + "}";
}

StepAnalysis analyze_step(const std::vector<double>& t_s, const std::vector<double>& y, double r,
                          double t_step_s) {
  StepAnalysis a;
  if (t_s.size() != y.size() || t_s.empty() || r == 0.0) return a;
  std::size_t k0 = 0;
  while (k0 < t_s.size() && t_s[k0] < t_step_s) ++k0;
  // Error normalised by the step: starts at 1 and should go to 0. Sign changes count with a
  // hysteresis of ±0.5 % of the step, so numerical noise around zero makes no lobes.
  constexpr double kHysteresis = 0.005;
  std::vector<double> crossings;  // times of sign changes of e
  std::vector<double> lobe_peak;  // max |e| between consecutive sign changes
  double peak = 0.0;
  bool positive = true;  // e starts at +1
  double t10 = -1.0, t90 = -1.0;
  for (std::size_t k = k0; k < t_s.size(); ++k) {
    const double e = 1.0 - y[k] / r;
    a.overshoot = std::max(a.overshoot, -e);
    if (t10 < 0.0 && y[k] / r >= 0.1) t10 = t_s[k];
    if (t90 < 0.0 && y[k] / r >= 0.9) t90 = t_s[k];
    if ((positive && e < -kHysteresis) || (!positive && e > kHysteresis)) {
      crossings.push_back(t_s[k]);
      lobe_peak.push_back(peak);
      peak = 0.0;
      positive = !positive;
    }
    peak = std::max(peak, std::abs(e));
  }
  if (t10 >= 0.0 && t90 >= 0.0) a.rise_time_s = t90 - t10;
  // lobe_peak[0] is the initial transient (e starts at 1); completed oscillation lobes follow.
  a.lobes = static_cast<int>(lobe_peak.size()) - 1;
  if (a.lobes >= 3) {
    // Per-period growth from the lobes after the first oscillation lobe (two lobes per period).
    const double first = lobe_peak[1], last = lobe_peak.back();
    const double n_periods = 0.5 * static_cast<double>(lobe_peak.size() - 2);
    a.growth = first > 0.0 ? std::pow(last / first, 1.0 / n_periods) : 0.0;
    a.period_s =
        2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  }
  return a;
}

TuneResult tune(const config::ScenarioConfig& scenario, const plugin::Registry& registry,
                const TuneOptions& options) {
  Tuner tuner(scenario, registry, options);
  return tuner.run();
}

std::string replace_top_level_block(const std::string& text, const std::string& key,
                                    const std::string& block) {
  std::istringstream in(text);
  std::string line, out;
  bool inside = false, replaced = false;
  while (std::getline(in, line)) {
    const bool top_level = !line.empty() && line[0] != ' ' && line[0] != '\t' && line[0] != '#';
    if (inside) {
      if (top_level) {
        inside = false;
      } else {
        continue;  // a line of the old block (indented, blank or comment)
      }
    }
    if (!replaced && top_level && line.rfind(key + ":", 0) == 0) {
      out += block;
      inside = true;
      replaced = true;
      continue;
    }
    out += line + "\n";
  }
  if (!replaced) {
    if (!out.empty() && out.back() != '\n') out += "\n";
    out += block;
  }
  return out;
}

void write_gains(const std::filesystem::path& file, const TuneResult& result) {
  std::ifstream in(file);
  if (!in)
    throw ConfigError(SourceLocation{file.string()}, "--write",
                      "cannot read '" + file.string() + "' to write the gains into");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(SourceLocation{file.string(), e.mark.line + 1, e.mark.column + 1}, "",
                      std::string("not valid YAML: ") + e.msg);
  }
  if (!root.IsMap())
    throw ConfigError(SourceLocation{file.string()}, "",
                      "expected a YAML mapping (a scenario, vehicle or vehicle spec file)");
  auto apply = [&](YAML::Node map) {
    for (const auto& [k, v] : result.gains_yaml) map[k] = YAML::Load(v);
    return map;
  };
  YAML::Emitter em;
  em.SetFloatPrecision(6);
  em.SetDoublePrecision(6);
  std::string key;
  if (root["controller"]) {
    key = "controller";
    YAML::Node ctl = root["controller"];
    if (!ctl.IsMap() || !ctl["type"] || ctl["type"].as<std::string>() != result.controller)
      throw ConfigError(
          SourceLocation{file.string()}, "controller.type",
          "the scenario's controller is not '" + result.controller + "', whose gains were tuned");
    YAML::Node params = ctl["params"] && ctl["params"].IsMap() ? ctl["params"] : YAML::Node();
    YAML::Node out;
    out["type"] = result.controller;
    out["params"] = apply(params.IsMap() ? params : YAML::Node(YAML::NodeType::Map));
    for (const auto& kv : ctl)
      if (kv.first.as<std::string>() != "type" && kv.first.as<std::string>() != "params")
        out[kv.first] = kv.second;
    YAML::Node wrap;
    wrap["controller"] = out;
    em << wrap;
  } else {
    key = "controller_defaults";
    YAML::Node defaults = root["controller_defaults"] && root["controller_defaults"].IsMap()
                              ? root["controller_defaults"]
                              : YAML::Node(YAML::NodeType::Map);
    YAML::Node mine = defaults[result.controller] && defaults[result.controller].IsMap()
                          ? defaults[result.controller]
                          : YAML::Node(YAML::NodeType::Map);
    YAML::Node out = YAML::Clone(defaults);
    out[result.controller] = apply(YAML::Clone(mine));
    out[result.controller].SetStyle(YAML::EmitterStyle::Flow);
    YAML::Node wrap;
    wrap["controller_defaults"] = out;
    em << wrap;
  }
  std::string block = std::string(em.c_str()) + "\n";
  io::write_file_atomic(file, replace_top_level_block(text, key, block));
}

}  // namespace evtol::tune
