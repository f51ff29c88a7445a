// `evtolsim plugins`: what the loader finds on the search path, each plugin's parameter schema,
// and every refused file with its reason.
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "evtol/plugin/registry.hpp"

namespace evtol::app {
namespace {

struct PluginsOptions {
  std::vector<std::string> paths;
  std::string kind;
  std::string name;
  bool no_default = false;
};

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string range_text(const evtol_param_spec& p) {
  if (p.type == EVTOL_PARAM_STRING && p.choices) {
    std::string s = "{";
    for (const char* const* c = p.choices; *c; ++c)
      s += (c == p.choices ? "" : ", ") + std::string(*c);
    return s + "}";
  }
  if (!p.has_min && !p.has_max) return "";
  return "[" + (p.has_min ? num(p.min) : std::string("-inf")) + ", " +
         (p.has_max ? num(p.max) : std::string("inf")) + "]";
}

std::string default_text(const evtol_param_spec& p) {
  if (p.required) return "(required)";
  switch (p.type) {
    case EVTOL_PARAM_REAL:
      return num(p.default_real);
    case EVTOL_PARAM_INT:
      return num(p.default_real);
    case EVTOL_PARAM_BOOL:
      return p.default_real != 0.0 ? "true" : "false";
    case EVTOL_PARAM_STRING:
      return std::string("\"") + (p.default_string ? p.default_string : "") + "\"";
    case EVTOL_PARAM_VEC3:
      return "[" + num(p.default_vec3[0]) + ", " + num(p.default_vec3[1]) + ", " +
             num(p.default_vec3[2]) + "]";
    case EVTOL_PARAM_REAL_LIST:
      return "[]";
  }
  return "";
}

std::string pad(std::string s, std::size_t w) {
  if (s.size() < w) s.append(w - s.size(), ' ');
  return s;
}

int run_plugins(const PluginsOptions& o) {
  plugin::SearchPathOptions sp;
  for (const auto& p : o.paths) sp.cli.emplace_back(p);
  sp.cli_source = "--path";
  sp.use_default_dirs = !o.no_default;
  sp.use_env = !o.no_default;
  plugin::Registry reg;
  reg.scan(plugin::search_path(sp));

  std::printf("Search path (in precedence order):\n");
  for (const auto& d : reg.searched()) {
    std::error_code ec;
    const bool exists = std::filesystem::is_directory(d.dir, ec);
    std::printf("  %s  (%s)%s\n", d.dir.c_str(), d.source.c_str(), exists ? "" : "  [not found]");
  }

  std::size_t shown = 0;
  std::string out;
  for (const auto& p : reg.plugins()) {
    if (!o.kind.empty() && plugin::kind_name(p.kind) != o.kind) continue;
    if (!o.name.empty() && p.name != o.name) continue;
    ++shown;
    out += "\n" + plugin::kind_name(p.kind) + " " + p.name + " " + p.version + "\n";
    out += "  file: " + p.origin + "\n";
    if (!p.description.empty()) out += "  " + p.description + "\n";
    const auto params = p.params();
    if (params.empty()) {
      out += "  parameters: none\n";
      continue;
    }
    std::vector<std::array<std::string, 6>> rows;
    rows.push_back({"key", "type", "unit", "range", "default", "doc"});
    for (const auto& s : params)
      rows.push_back({s.key, plugin::param_type_name(s.type), s.unit ? s.unit : "", range_text(s),
                      default_text(s), s.doc ? s.doc : ""});
    std::array<std::size_t, 6> w{};
    for (const auto& r : rows)
      for (std::size_t c = 0; c < 5; ++c) w[c] = std::max(w[c], r[c].size());
    out += "  parameters:\n";
    for (const auto& r : rows) {
      std::string line = "    ";
      for (std::size_t c = 0; c < 5; ++c) line += pad(r[c], w[c] + 2);
      out += line + r[5] + "\n";
    }
  }
  std::printf("\nPlugins found: %zu%s\n%s", shown,
              (o.kind.empty() && o.name.empty()) ? "" : " (filtered)", out.c_str());
  if (!reg.refused().empty()) {
    std::printf("\nRefused files: %zu\n", reg.refused().size());
    for (const auto& r : reg.refused()) {
      std::printf("  %s\n    Reason: %s\n", r.file.c_str(), r.reason.c_str());
      if (!r.provides.empty()) {
        std::string s;
        for (const auto& p : r.provides) s += (s.empty() ? "" : ", ") + p;
        std::printf("    Declares: %s\n", s.c_str());
      }
    }
  }
  if (!o.name.empty() && shown == 0) {
    std::fprintf(stderr, "error: no %splugin named '%s' was found\n",
                 o.kind.empty() ? "" : (o.kind + " ").c_str(), o.name.c_str());
    return 1;
  }
  return 0;
}

void setup_plugins(CLI::App& root, CommandContext& ctx) {
  auto opts = std::make_shared<PluginsOptions>();
  CLI::App* cmd = root.add_subcommand(
      "plugins",
      "List the controller and metric plugins found on the search path, with their parameter "
      "schemas, and every refused plugin file with the reason.\nSearch path, in precedence "
      "order: --path DIR..., EVTOL_PLUGIN_PATH (colon-separated), then the plugin folder of this "
      "build or install. The current directory is never searched implicitly.");
  cmd->add_option("--path", opts->paths, "Extra plugin folder to search first (repeatable)")
      ->type_name("DIR");
  cmd->add_option("--kind", opts->kind, "Show only this kind")
      ->check(CLI::IsMember({"controller", "metric"}));
  cmd->add_option("--name", opts->name, "Show only the plugin with this name");
  cmd->add_flag("--only-paths", opts->no_default,
                "Search only the --path folders (not EVTOL_PLUGIN_PATH or the default folder)");
  cmd->callback([opts, &ctx] { ctx.exit_code = run_plugins(*opts); });
}

}  // namespace

EVTOL_REGISTER_COMMAND("plugins", 30, setup_plugins);

}  // namespace evtol::app
