// `evtolsim run SCENARIO --out DIR`: loads and resolves a scenario, flies it with the engine's
// time loop and writes DIR/{scenario.resolved.yaml, run.log, timeseries.csv, run.json}, then the
// metric report (metrics.json, report.md, plots/) unless --no-metrics.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <string>
#include <vector>

#include "command.hpp"
#include "evtol/config/scenario.hpp"
#include "evtol/core/error.hpp"
#include "evtol/core/io.hpp"
#include "evtol/core/log.hpp"
#include "evtol/metrics/evaluate.hpp"
#include "evtol/plugin/registry.hpp"
#include "evtol/sim/simulation.hpp"

namespace evtol::app {
namespace {

struct RunOptions {
  std::string scenario;
  std::string out_dir;
  std::vector<std::string> overrides;
  std::vector<std::string> plugin_paths;
  bool force = false;
  bool no_metrics = false;
};

/// Creates `dir`, refusing a non-empty one unless `force` (then the outputs of a previous run are
/// removed first, so no stale file is mistaken for this run's; other files are left alone).
void prepare_out_dir(const std::filesystem::path& dir, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) {
      throw ConfigError(SourceLocation{dir.string(), 0, 0}, "--out",
                        "exists and is not a folder; expected an empty or new output folder");
    }
    if (!fs::is_empty(dir, ec) && !force) {
      throw ConfigError(SourceLocation{dir.string(), 0, 0}, "--out",
                        "output folder is not empty; refusing to overwrite a previous run "
                        "(use --force to overwrite, or choose another --out)");
    }
  }
  if (force) {
    for (const char* name : {"timeseries.csv", "run.json", "run.log", "scenario.resolved.yaml",
                             "metrics.json", "report.md", "plots"}) {
      fs::remove_all(dir / name, ec);
    }
  }
  fs::create_directories(dir, ec);
  if (ec) {
    throw ConfigError(SourceLocation{dir.string(), 0, 0}, "--out",
                      "cannot create the output folder: " + ec.message());
  }
}

std::string hms(double s) {
  if (!(s >= 0.0) || s > 1e7) return "--:--";
  const long t = static_cast<long>(s + 0.5);
  return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, (t / 60) % 60, t % 60)
                   : fmt::format("{:02}:{:02}", t / 60, t % 60);
}

int run_command(const RunOptions& opt) {
  namespace fs = std::filesystem;
  auto log = log::get("sim");
  config::ScenarioConfig scn = config::load_scenario(opt.scenario, opt.overrides);
  const fs::path out = opt.out_dir;
  prepare_out_dir(out, opt.force);
  io::write_file_atomic(out / "scenario.resolved.yaml", scn.resolved_yaml);
  log::add_file_sink((out / "run.log").string());
  struct SinkGuard {
    ~SinkGuard() { log::remove_file_sinks(); }
  } guard;
  log->info("scenario '{}' ({}): vehicle '{}', controller '{}', aero '{}', dt {} s, t_end {} s",
            scn.name, scn.file.string(), scn.vehicle.name, scn.controller.type, scn.aero.type,
            scn.time.dt_s, scn.time.t_end_s);

  plugin::Registry registry;
  plugin::SearchPathOptions sp;
  for (const auto& p : opt.plugin_paths) sp.cli.emplace_back(p);
  sp.scenario = scn.plugin_paths;
  registry.scan(plugin::search_path(sp));
  sim::SimulationOptions so;
  so.out_dir = out;
  const bool tty = ::isatty(STDERR_FILENO) == 1;
  so.progress_interval_wall_s = tty ? 0.25 : 5.0;
  so.on_progress = [tty, log](double t, double t_end, double wall) {
    const double rate = wall > 0.0 ? t / wall : 0.0;
    const double eta = rate > 0.0 ? (t_end - t) / rate : -1.0;
    if (tty) {
      std::fprintf(stderr, "\r  t = %8.3f / %.1f s   wall %s   %.0fx real time   ETA %s (time limit) ",
                   t, t_end, hms(wall).c_str(), rate, hms(eta).c_str());
      std::fflush(stderr);
    } else {
      log->info("progress: t = {:.3f} / {:.1f} s simulated, wall {:.1f} s, {:.0f}x real time, "
                "ETA {} at the time limit",
                t, t_end, wall, rate, hms(eta));
    }
  };
  sim::Simulation sim(scn,
                      sim::make_instance_controller(
                          registry.create_controller(scn.controller, scn.vehicle)),
                      so);
  const record::RunSummary* summary = nullptr;
  try {
    summary = &sim.run();
  } catch (const PhysicsError& e) {
    if (tty) std::fputc('\n', stderr);
    log->error("{} (outputs up to this point are in {})", e.what(), out.string());
    throw;
  }
  if (tty) std::fputc('\n', stderr);
  log->info("done: {} after {:.3f} s simulated in {:.3f} s wall ({:.0f}x real time); final "
            "position error {:.3f} m, max cross-track {:.3f} m, max altitude overshoot {:.3f} m, "
            "{} saturated control steps",
            summary->completed ? "route completed" : "route NOT completed", summary->duration_s,
            summary->wall_time_s, summary->real_time_factor, summary->final_position_error_m,
            summary->max_cross_track_m, summary->max_altitude_overshoot_m,
            summary->saturation_steps);
  if (!summary->completed) log->warn("stopped by '{}' before the route was completed", summary->stop_reason);

  if (!opt.no_metrics && scn.output.report && scn.output.timeseries) {
    metrics::ReportOptions ro;
    ro.plots = scn.output.plots;
    ro.title = fmt::format("{} — {}", scn.name, scn.vehicle.name);
    metrics::evaluate_and_report(out, &scn.vehicle, scn.metrics, registry, ro);
    log->info("metrics written to {}", (out / "metrics.json").string());
  }
  std::printf("%s\n", (out / "run.json").string().c_str());
  return 0;
}

void setup_run(CLI::App& root, CommandContext& ctx) {
  auto opt = std::make_shared<RunOptions>();
  CLI::App* cmd = root.add_subcommand(
      "run",
      "Fly a scenario: writes DIR/scenario.resolved.yaml, run.log, timeseries.csv, run.json and "
      "(unless --no-metrics) metrics.json, report.md and plots/.");
  cmd->add_option("scenario", opt->scenario, "Scenario YAML file")->required();
  cmd->add_option("--out,-o", opt->out_dir, "Output folder (must be empty or new)")->required();
  cmd->add_option("--set", opt->overrides,
                  "Override a scenario value, key.path=value (repeatable), e.g. time.t_end_s=30");
  cmd->add_flag("--force", opt->force, "Write into a non-empty output folder");
  cmd->add_option("--plugin-path", opt->plugin_paths,
                  "Extra folder to load plugins from (repeatable; searched first)");
  cmd->add_flag("--no-metrics", opt->no_metrics, "Skip the metric evaluators and the report");
  cmd->callback([opt, &ctx] { ctx.exit_code = run_command(*opt); });
}

}  // namespace

EVTOL_REGISTER_COMMAND("run", 10, setup_run);

}  // namespace evtol::app
