#pragma once
// The evaluation driver and the report writer: runs metric evaluator plugins (through the plugin
// registry, like every plugin) on a time series, collects what they write into their result sinks,
// and writes DIR/metrics.json, DIR/report.md and DIR/plots/*.png. `evtolsim run` calls
// evaluate_and_report() after a run; `evtolsim metrics` and `evtolsim compare` use the rest.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "evtol/config/scenario.hpp"
#include "evtol/config/vehicle.hpp"
#include "evtol/metrics/timeseries.hpp"
#include "evtol/plugin/abi.h"

namespace evtol::plugin {
class Registry;
}

namespace evtol::metrics {

/// One curve an evaluator emitted (grouped into a figure by plot_id).
struct Curve {
  std::string plot_id, plot_title, label, x_label, y_label;
  std::vector<double> x, y;
  bool log_x = false, log_y = false;
};

/// One table an evaluator emitted, for report.md.
struct Table {
  std::string id, title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

/// Everything one evaluator produced.
struct MetricResult {
  std::string name;             ///< plugin name (the key in metrics.json)
  std::string version;
  nlohmann::json values = nlohmann::json::object();  ///< the tree built from number()/text() paths
  nlohmann::json units = nlohmann::json::object();   ///< path -> unit, for numbers that gave one
  std::vector<Curve> curves;
  std::vector<Table> tables;
};

struct EvaluationResults {
  std::vector<MetricResult> metrics;
  std::string vehicle_name;     ///< "" if evaluated without a vehicle
  int passengers = 0;
  double mass_kg = 0.0;
};

/// Sets `path` ("a.b", "phases[1].a_v") in a JSON tree, creating objects and arrays on the way.
/// Throws std::invalid_argument for a malformed path.
void set_json_path(nlohmann::json& root, const std::string& path, nlohmann::json value);

/// The four built-in evaluators with their default parameters (maneuverability, responsiveness,
/// efficiency, smoothness), as requests `metrics[i]`.
std::vector<config::PluginRequest> default_metric_requests();

/// Runs every requested evaluator on `series` (vehicle may be null). Plugin errors become
/// ConfigError / RuntimeError naming the plugin (registry rules).
EvaluationResults evaluate(const TimeSeries& series, const evtol_vehicle_info* vehicle,
                           const std::vector<config::PluginRequest>& requests,
                           const plugin::Registry& registry);

struct ReportOptions {
  std::string title = "evtolsim motion-performance report";
  bool plots = true;            ///< write PNGs with gnuplot (pngcairo); skipped with a warning
                                ///< naming the reason if gnuplot is not installed
};

/// Writes out_dir/metrics.json, out_dir/report.md and out_dir/plots/*.png (atomically, each file).
void write_report(const std::filesystem::path& out_dir, const TimeSeries& series,
                  const EvaluationResults& results, const ReportOptions& options = {});

/// After a run: reads run_dir/timeseries.csv (and run_dir/run.json's phases), evaluates the
/// requests (default_metric_requests() if empty) and writes the report into run_dir.
/// Returns the results (also written to run_dir/metrics.json).
EvaluationResults evaluate_and_report(const std::filesystem::path& run_dir,
                                      const config::VehicleConfig* vehicle,
                                      const std::vector<config::PluginRequest>& requests,
                                      const plugin::Registry& registry,
                                      const ReportOptions& options = {});

/// `evtolsim compare`: reads each run_dir's metrics.json and timeseries.csv and writes
/// out_dir/compare.json, out_dir/report.md (side-by-side tables, ratios against the first run,
/// per-passenger energy) and overlaid plots.
void write_comparison(const std::vector<std::filesystem::path>& run_dirs,
                      const std::filesystem::path& out_dir, const ReportOptions& options = {});

}  // namespace evtol::metrics
