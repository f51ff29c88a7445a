#pragma once
// `evtolsim tune`: Ziegler–Nichols gain tuning on the control model (paper §2.3). For each loop of
// the cascade, from the inside out (body rate → attitude → vertical speed → altitude →
// horizontal speed → horizontal position), the loop is made P-only and its gain raised until a
// small setpoint step no longer decays (ultimate gain K_u, by bisection on the per-period growth
// of the oscillation amplitude; period T_u from the zero crossings). The PID loops are seeded with
// the classic rule K_p = 0.6 K_u, T_i = T_u/2, T_d = T_u/8 and the P loops with K_p = 0.5 K_u;
// then the gains are reduced (K_i halved and K_p × 0.8 per round, so the derivative share grows)
// until a step in that loop overshoots by less than 1 % of its height.
// The engine's Simulation runs every experiment in memory (no files).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "evtol/config/scenario.hpp"
#include "evtol/plugin/registry.hpp"

namespace evtol::tune {

/// One tuned loop.
struct LoopResult {
  std::string loop;                     ///< "roll_rate", "roll", ..., "vz", "z", "vx", "x"
  std::string gain_key;                 ///< the controller parameter that holds its P gain
  bool has_ultimate = false;            ///< an ultimate gain was found below the search bound
  double k_u = 0.0;                     ///< ultimate gain
  double t_u_s = 0.0;                   ///< ultimate period
  double kp = 0.0, ki = 0.0, kd = 0.0;  ///< final gains (ki, kd zero for P loops)
  double overshoot = 0.0;               ///< of the final step response, fraction of the step
  double rise_time_s = 0.0;             ///< 10 % → 90 % of the final step response
  int refinements = 0;                  ///< reduction rounds after the ZN seed
  int simulations = 0;
};

struct TuneOptions {
  /// Axes to tune: any of roll, pitch, yaw, z, x (x also sets y: the horizontal gains are shared).
  std::vector<std::string> axes = {"roll", "pitch", "yaw", "z", "x"};
  double overshoot_limit = 0.01;  ///< the "no overshoot" criterion (fraction of the step)
  int max_refinements = 16;
  double k_max = 1e4;  ///< search bound on K_u
};

struct TuneResult {
  std::string controller;  ///< plugin name
  std::vector<LoopResult> loops;
  /// Final parameter values that tune set (gain keys only), as YAML flow values by key.
  std::map<std::string, std::string> gains_yaml;
  /// The same as one YAML flow mapping.
  [[nodiscard]] std::string gains_flow_yaml() const;
};

/// Runs the experiments on `scenario`'s vehicle with its controller plugin (which must declare
/// the step-test parameters mode/step_loop/step_size/step_time_s, as pid_lookahead and
/// jerk_limited do). Throws ConfigError for an unknown axis or an unsuitable controller.
TuneResult tune(const config::ScenarioConfig& scenario, const plugin::Registry& registry,
                const TuneOptions& options = {});

/// Writes the gains into a YAML file atomically, keeping every other top-level block as it is:
/// a scenario (has `controller:`) gets them in controller.params; any other file (a vehicle or a
/// vehicle_gen spec) in controller_defaults.<controller>. Existing keys there are updated, other
/// keys kept.
void write_gains(const std::filesystem::path& file, const TuneResult& result);

/// Text helper (exposed for tests): replaces the top-level block `key:` (its line and the
/// indented lines after it) with `block` (which must end with a newline), or appends it.
std::string replace_top_level_block(const std::string& text, const std::string& key,
                                    const std::string& block);

/// Step-response figures of a sampled signal y(t) (relative to its pre-step value) for a step of
/// height r at t_step: exposed for tests.
struct StepAnalysis {
  double growth = 0.0;       ///< per-period growth of the oscillation amplitude (< 1: decaying)
  double period_s = 0.0;     ///< mean oscillation period (0 if no oscillation)
  int lobes = 0;             ///< completed half-waves of the error after the first zero crossing
  double overshoot = 0.0;    ///< max (y − r)/r after the step, ≥ 0
  double rise_time_s = 0.0;  ///< 10 % → 90 % of r (0 if never reached)
};
StepAnalysis analyze_step(const std::vector<double>& t_s, const std::vector<double>& y, double r,
                          double t_step_s);

}  // namespace evtol::tune
