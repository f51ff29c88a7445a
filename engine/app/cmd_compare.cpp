// `evtolsim compare RUN_DIR... --out DIR`: side-by-side tables of several runs' metrics with
// ratios against the first run, per-passenger energy, and overlaid plots.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "command.hpp"
#include "evtol/metrics/evaluate.hpp"

namespace evtol::app {
namespace {

struct CompareOptions {
  std::vector<std::string> runs;
  std::string out;
  bool no_plots = false;
};

void setup_compare_command(CLI::App& root, CommandContext& ctx) {
  auto opt = std::make_shared<CompareOptions>();
  CLI::App* cmd = root.add_subcommand(
      "compare",
      "Compare runs side by side (e.g. Octorotor vs Dodecarotor, or two controllers): tables per "
      "metric with ratios against the first run, and overlaid plots");
  cmd->add_option("runs", opt->runs, "Run folders (each with metrics.json; timeseries.csv and "
                                     "curves.json for overlays)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", opt->out, "Output folder (report.md, compare.json, plots/)")->required();
  cmd->add_flag("--no-plots", opt->no_plots, "Do not write PNG plots");
  cmd->callback([opt, &ctx] {
    std::vector<std::filesystem::path> dirs(opt->runs.begin(), opt->runs.end());
    metrics::ReportOptions ro;
    ro.plots = !opt->no_plots;
    metrics::write_comparison(dirs, opt->out, ro);
    std::printf("comparison of %zu runs written to %s/report.md and %s/compare.json\n",
                dirs.size(), opt->out.c_str(), opt->out.c_str());
    ctx.exit_code = 0;
  });
}

}  // namespace

EVTOL_REGISTER_COMMAND("compare", 60, setup_compare_command);

}  // namespace evtol::app
