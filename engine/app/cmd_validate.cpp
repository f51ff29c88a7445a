// `evtolsim validate FILE...`: checks vehicles, routes and scenarios without running anything and
// lists every problem of every file (not just the first), exiting non-zero if any file failed.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "command.hpp"
#include "evtol/config/route.hpp"
#include "evtol/config/scenario.hpp"
#include "evtol/config/vehicle.hpp"
#include "evtol/config/yaml_reader.hpp"
#include "evtol/core/error.hpp"
#if __has_include("evtol/plugin/registry.hpp")
#include "evtol/plugin/registry.hpp"
#define EVTOL_VALIDATE_PLUGIN_PARAMS 1
#endif

namespace evtol::app {
namespace {

struct ValidateOptions {
  std::vector<std::string> files;
  std::vector<std::string> overrides;
  std::string kind = "auto";
  std::vector<std::string> plugin_paths;
  bool check_plugins = false;
};

#ifdef EVTOL_VALIDATE_PLUGIN_PARAMS
/// The scenario's controller and metrics exist in the plugin search path and their params match
/// the schemas the plugins declare (vehicle controller_defaults merged under the controller's).
void validate_plugins(const config::ScenarioConfig& s, const ValidateOptions& opt,
                      DiagnosticList& diags) {
  plugin::SearchPathOptions where;
  for (const auto& p : opt.plugin_paths) where.cli.emplace_back(p);
  where.scenario = s.plugin_paths;
  plugin::Registry reg;
  reg.scan(plugin::search_path(where));
  auto check = [&](evtol_plugin_kind kind, const config::PluginRequest& req,
                   const plugin::ParamDefaults& defaults) {
    try {
      const plugin::PluginInfo& info = reg.require(kind, req);
      (void)reg.resolve_params(info, req, defaults);
    } catch (const ConfigError& e) {
      for (const auto& d : e.diagnostics()) diags.add(d);
    }
  };
  plugin::ParamDefaults controller_defaults;
  if (const auto it = s.vehicle.controller_defaults_yaml.find(s.controller.type);
      it != s.vehicle.controller_defaults_yaml.end()) {
    controller_defaults = plugin::ParamDefaults{it->second, s.vehicle.file};
  }
  check(EVTOL_KIND_CONTROLLER, s.controller, controller_defaults);
  for (const auto& m : s.metrics) check(EVTOL_KIND_METRIC, m, {});
}
#endif

/// Validates one file into `diags`; returns the kind it was checked as ("" if unknown).
std::string validate_one(const std::string& file, const ValidateOptions& opt,
                         DiagnosticList& diags) {
  namespace fs = std::filesystem;
  if (!fs::exists(file)) {
    diags.add(SourceLocation{file, 0, 0}, "", "file not found");
    return "";
  }
  if (fs::is_directory(file)) {
    diags.add(SourceLocation{file, 0, 0}, "", "is a folder; expected a YAML file");
    return "";
  }
  std::string kind = opt.kind;
  if (kind == "auto") {
    // A syntax error is reported by trying to parse it here; detection needs a parsed file.
    try {
      const auto doc = config::YamlDocument::load_file(file);
      DiagnosticList root;
      if (!doc.root_map(root).valid()) {
        diags.append(root);
        return "";
      }
    } catch (const ConfigError& e) {
      for (const auto& d : e.diagnostics()) diags.add(d);
      return "";
    }
    kind = config::detect_input_kind(file);
    if (kind.empty()) {
      diags.add(SourceLocation{file, 1, 1}, "",
                "cannot tell what kind of input this is: expected a vehicle (with rotors:), a "
                "route (waypoints:), a scenario (vehicle:, controller:) or a flow case (flow: or "
                "mesh:); use --kind to say which");
      return "";
    }
  }
  if (kind == "vehicle") {
    (void)config::load_vehicle(file, diags);
  } else if (kind == "route") {
    (void)config::load_route(file, diags);
  } else if (kind == "scenario") {
    const std::size_t before = diags.size();
    const config::ScenarioConfig s = config::load_scenario(file, opt.overrides, diags);
#ifdef EVTOL_VALIDATE_PLUGIN_PARAMS
    // Plugins only once the scenario itself is sound (its requests are then complete).
    if (opt.check_plugins && diags.size() == before) validate_plugins(s, opt, diags);
#else
    if (opt.check_plugins)
      diags.add(SourceLocation{file, 0, 0}, "",
                "--check-plugins: this build has no plugin registry to check plugins with");
    (void)s;
    (void)before;
#endif
  }
  // flow_case: its schema belongs to `evtolsim flow`, which validates it when it reads it.
  return kind;
}

void setup_validate(CLI::App& root, CommandContext& ctx) {
  auto opt = std::make_shared<ValidateOptions>();
  CLI::App* cmd = root.add_subcommand(
      "validate",
      "Check vehicle, route and scenario files (kind detected from their keys) and list every "
      "problem with file:line:column. Exit status 0 if all are valid, 2 otherwise.");
  cmd->add_option("files", opt->files, "YAML files to check")->required();
  cmd->add_option("--set", opt->overrides,
                  "Override a scenario value before checking, key.path=value (repeatable)");
  cmd->add_flag("--check-plugins", opt->check_plugins,
                "Also look up a scenario's controller and metric plugins and check their params "
                "against the schemas the plugins declare");
  cmd->add_option("--plugin-path", opt->plugin_paths,
                  "Extra plugin folder searched first when checking a scenario's plugins "
                  "(repeatable)");
  cmd->add_option("--kind", opt->kind, "Treat every file as this kind instead of detecting it")
      ->check(CLI::IsMember({"auto", "vehicle", "route", "scenario"}))
      ->capture_default_str();
  cmd->callback([opt, &ctx] {
    int failed = 0;
    std::size_t total_errors = 0;
    for (const auto& file : opt->files) {
      DiagnosticList diags;
      const std::string kind = validate_one(file, *opt, diags);
      if (diags.empty()) {
        if (kind == "flow_case")
          std::printf("OK %s (flow case: validated by `evtolsim flow`)\n", file.c_str());
        else
          std::printf("OK %s (%s)\n", file.c_str(), kind.c_str());
        continue;
      }
      ++failed;
      total_errors += diags.size();
      std::fflush(stdout);
      std::fprintf(stderr, "FAILED %s (%s): %zu error%s\n", file.c_str(),
                   kind.empty() ? "unknown kind" : kind.c_str(), diags.size(),
                   diags.size() == 1 ? "" : "s");
      // In file and line order (unknown keys are found last, when a mapping is finished).
      std::vector<Diagnostic> items = diags.items();
      std::stable_sort(items.begin(), items.end(), [](const Diagnostic& a, const Diagnostic& b) {
        return std::tie(a.where.file, a.where.line, a.where.column) <
               std::tie(b.where.file, b.where.line, b.where.column);
      });
      for (const auto& d : items) std::fprintf(stderr, "%s\n", d.format().c_str());
    }
    std::fflush(stdout);
    if (failed > 0) {
      std::fprintf(stderr, "%d of %zu file%s failed validation (%zu error%s)\n", failed,
                   opt->files.size(), opt->files.size() == 1 ? "" : "s", total_errors,
                   total_errors == 1 ? "" : "s");
      ctx.exit_code = 2;
    } else {
      ctx.exit_code = 0;
    }
  });
}

}  // namespace

EVTOL_REGISTER_COMMAND("validate", 20, setup_validate);

}  // namespace evtol::app
