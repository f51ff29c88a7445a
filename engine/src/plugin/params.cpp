// Validation of a plugin's `params:` against its declared schema, with the same located
// diagnostics as every other input (MapReader). The request carries the params as YAML text (it
// may include --set overrides); positions are taken from the scenario file itself: the params
// mapping is found again in that file by the request's key path, and each key whose value there is
// the same as in the text is read from the file (true line:col). Keys that only the text has (an
// override) are reported at the params mapping, saying so. Vehicle defaults are located the same
// way in the vehicle file.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>

#include "evtol/config/yaml_reader.hpp"
#include "internal.hpp"

namespace evtol::plugin {
namespace fs = std::filesystem;
using config::MapReader;
using config::YamlDocument;

ResolvedParams::ResolvedParams() : impl(std::make_unique<Impl>()) {}
ResolvedParams::~ResolvedParams() = default;
const evtol_params* ResolvedParams::c_params() const { return &impl->c; }

namespace {
std::string yaml_number(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (std::isnan(v)) return ".nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  // Shortest form that reads back exactly.
  for (int prec = 1; prec < 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) {
      s = buf;
      break;
    }
  }
  return s;
}
std::string yaml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

std::string ResolvedParams::to_yaml() const {
  std::string s = "{";
  for (std::size_t i = 0; i < impl->values.size(); ++i) {
    const auto& v = impl->values[i];
    s += (i ? ", " : "") + impl->keys[i] + ": ";
    switch (v.type) {
      case EVTOL_PARAM_REAL:
        s += yaml_number(v.real);
        break;
      case EVTOL_PARAM_INT:
        s += std::to_string(v.integer);
        break;
      case EVTOL_PARAM_BOOL:
        s += v.boolean ? "true" : "false";
        break;
      case EVTOL_PARAM_STRING:
        s += yaml_string(v.string ? v.string : "");
        break;
      case EVTOL_PARAM_VEC3:
        s += "[" + yaml_number(v.vec3[0]) + ", " + yaml_number(v.vec3[1]) + ", " +
             yaml_number(v.vec3[2]) + "]";
        break;
      case EVTOL_PARAM_REAL_LIST:
        s += "[";
        for (std::size_t k = 0; k < v.list_length; ++k)
          s += (k ? ", " : "") + yaml_number(v.list[k]);
        s += "]";
        break;
    }
  }
  return s + "}";
}

namespace {

/// One layer of parameters: the YAML text, and (when found) the same mapping in its source file.
struct Layer {
  std::string label;        // "" for the scenario, "vehicle defaults" for the vehicle
  std::string key_prefix;   // "controller.params", "controller_defaults.hover_hold"
  SourceLocation fallback;  // where to report keys that are not found in the file
  DiagnosticList text_diags, file_diags;
  std::optional<YamlDocument> text_doc, file_doc;
  std::optional<MapReader> text, file;

  [[nodiscard]] bool has(const std::string& key) const { return text && text->has(key); }
  /// Reads from the file when the file holds the same value, else from the text.
  [[nodiscard]] bool from_file(const std::string& key) const {
    return file && file->has(key) && file->dump(key) == text->dump(key);
  }
};

bool trivially_empty(const std::string& text) {
  std::string t;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) t += c;
  return t.empty() || t == "{}" || t == "~" || t == "null";
}

/// Splits "metrics[2].x" into ("metrics", 2), ("x", -1).
std::vector<std::pair<std::string, int>> split_key_path(const std::string& path) {
  std::vector<std::pair<std::string, int>> out;
  std::stringstream ss(path);
  std::string tok;
  while (std::getline(ss, tok, '.')) {
    if (tok.empty()) continue;
    int index = -1;
    if (const auto b = tok.find('['); b != std::string::npos) {
      index = std::atoi(tok.c_str() + b + 1);
      tok = tok.substr(0, b);
    }
    out.emplace_back(tok, index);
  }
  return out;
}

/// Moves diagnostics [from, end) of `src` into `dst`, rewriting location and key path for text
/// layers that have no file position.
void transfer(const DiagnosticList& src, std::size_t from, DiagnosticList& dst, const Layer& layer,
              bool relocate) {
  for (std::size_t i = from; i < src.size(); ++i) {
    Diagnostic d = src.items()[i];
    if (relocate) {
      if (!layer.key_prefix.empty())
        d.key_path = d.key_path.empty() ? layer.key_prefix : layer.key_prefix + "." + d.key_path;
      if (!layer.fallback.file.empty()) {
        d.where = layer.fallback;
        if (layer.file) d.message += " (value from a --set override, not from this file)";
      }
    }
    dst.add(std::move(d));
  }
}

/// Parses the layer's text; reports a syntax error or a non-mapping at the fallback position.
void parse_text(Layer& layer, const std::string& text, const std::string& name,
                DiagnosticList& diags) {
  if (trivially_empty(text)) return;
  try {
    layer.text_doc.emplace(YamlDocument::load_string(text, name));
  } catch (const ConfigError& e) {
    diags.add(layer.fallback, layer.key_prefix,
              std::string("parameters are not valid YAML: ") + e.what());
    return;
  }
  MapReader r = layer.text_doc->root_map(layer.text_diags);
  if (!r.valid()) {
    diags.add(layer.fallback, layer.key_prefix,
              "expected a mapping of parameters (key: value), got " + layer.text_doc->dump());
    return;
  }
  layer.text = r;
}

/// Finds the scenario's params mapping again in the scenario file, by key path.
void locate_in_scenario(Layer& layer, const fs::path& file, const std::string& request_path) {
  std::error_code ec;
  if (file.empty() || !fs::is_regular_file(file, ec)) return;
  try {
    layer.file_doc.emplace(YamlDocument::load_file(file));
  } catch (const std::exception&) {
    return;
  }
  std::optional<MapReader> cur = layer.file_doc->root_map(layer.file_diags);
  for (const auto& [key, index] : split_key_path(request_path)) {
    if (!cur || !cur->valid()) return;
    if (index >= 0) {
      if (cur->kind_of(key) != "sequence") return;
      auto items = cur->list_of_maps(key, false);
      if (index >= static_cast<int>(items.size())) return;
      cur = items[static_cast<std::size_t>(index)];
    } else {
      if (cur->kind_of(key) != "mapping") return;
      cur = cur->map(key);
    }
  }
  if (!cur || !cur->valid() || cur->kind_of("params") != "mapping") return;
  layer.file = cur->map("params");
}

/// Finds `<...>.<plugin name>: {mapping}` in the vehicle file (the vehicle's defaults block).
std::optional<MapReader> find_named_map(MapReader r, const std::string& name, int depth) {
  if (!r.valid()) return std::nullopt;
  if (r.kind_of(name) == "mapping") return r.map(name);
  if (depth == 0) return std::nullopt;
  for (const auto& k : r.keys()) {
    if (r.kind_of(k) != "mapping") continue;
    if (auto found = find_named_map(r.map(k), name, depth - 1)) return found;
  }
  return std::nullopt;
}

}  // namespace

std::unique_ptr<ResolvedParams> Registry::resolve_params(const PluginInfo& plugin,
                                                         const config::PluginRequest& request,
                                                         const ParamDefaults& defaults) const {
  DiagnosticList diags;
  const std::string who = kind_name(plugin.kind) + " '" + plugin.name + "'";

  // Scenario layer.
  Layer scen;
  scen.key_prefix = (request.key_path.empty() ? std::string() : request.key_path + ".") + "params";
  scen.fallback = request.params_where.file.empty() ? request.where : request.params_where;
  const fs::path scen_file = !request.params_where.file.empty()
                                 ? fs::path(request.params_where.file)
                                 : fs::path(request.where.file);
  parse_text(scen, request.params_yaml, scen.key_prefix, diags);
  if (scen.text) locate_in_scenario(scen, scen_file, request.key_path);

  // Vehicle-defaults layer.
  Layer veh;
  veh.label = "vehicle defaults";
  veh.fallback = SourceLocation{defaults.file.string(), 0, 0};
  veh.key_prefix = "defaults of " + plugin.name;
  parse_text(veh, defaults.yaml, veh.key_prefix, diags);
  if (veh.text && !defaults.file.empty()) {
    std::error_code ec;
    if (fs::is_regular_file(defaults.file, ec)) {
      try {
        veh.file_doc.emplace(YamlDocument::load_file(defaults.file));
        if (auto m = find_named_map(veh.file_doc->root_map(veh.file_diags), plugin.name, 2)) {
          veh.file = *m;
          veh.key_prefix = m->path();
        }
      } catch (const std::exception&) {
      }
    }
  }

  // The readers above report into their layer's lists (root_map binds them); reads below go
  // through read_one(), which moves new diagnostics into `diags`, relocated where needed.
  auto result = std::make_unique<ResolvedParams>();
  auto& R = *result->impl;
  const auto specs = plugin.params();
  R.values.resize(specs.size());
  R.keys.resize(specs.size());

  for (std::size_t i = 0; i < specs.size(); ++i) {
    const evtol_param_spec& s = specs[i];
    const std::string key = s.key;
    evtol_param_value& v = R.values[i];
    v.struct_size = sizeof(evtol_param_value);
    v.type = s.type;
    R.keys[i] = key;
    // Defaults first.
    v.real = s.default_real;
    v.integer = static_cast<std::int64_t>(std::llround(s.default_real));
    v.boolean = s.default_real != 0.0 ? 1 : 0;
    for (int k = 0; k < 3; ++k) v.vec3[k] = s.default_vec3[k];
    v.string = R.strings.emplace_back(s.default_string ? s.default_string : "").c_str();
    auto& list_storage = R.lists.emplace_back();

    Layer* layer = scen.has(key) ? &scen : (veh.has(key) ? &veh : nullptr);
    if (!layer) {
      if (s.required) {
        const SourceLocation at = scen.file ? scen.file->where() : scen.fallback;
        diags.add(at, scen.key_prefix + "." + key,
                  "missing required parameter '" + key + "' of " + who + " (" +
                      param_type_name(s.type) +
                      (s.unit && *s.unit ? ", " + std::string(s.unit) : "") +
                      (s.doc && *s.doc ? ": " + std::string(s.doc) : "") + ")");
      }
      continue;
    }
    const bool use_file = layer->from_file(key);
    MapReader& r = use_file ? *layer->file : *layer->text;
    DiagnosticList& sink = use_file ? layer->file_diags : layer->text_diags;
    const std::size_t before = sink.size();
    config::Range range;
    if (s.has_min) range.min = s.min;
    if (s.has_max) range.max = s.max;
    bool ok = false;
    switch (s.type) {
      case EVTOL_PARAM_REAL:
        ok = r.optional(key, v.real, range);
        break;
      case EVTOL_PARAM_INT: {
        int x = 0;
        ok = r.optional(key, x, range);
        if (ok) v.integer = x;
        break;
      }
      case EVTOL_PARAM_BOOL: {
        bool b = false;
        ok = r.optional(key, b);
        if (ok) v.boolean = b ? 1 : 0;
        break;
      }
      case EVTOL_PARAM_STRING: {
        std::string text;
        if (s.choices) {
          std::vector<std::string> choices;
          for (const char* const* c = s.choices; *c; ++c) choices.emplace_back(*c);
          ok = r.optional_enum(key, text, choices);
        } else {
          ok = r.optional(key, text);
        }
        if (ok) v.string = R.strings.emplace_back(std::move(text)).c_str();
        break;
      }
      case EVTOL_PARAM_VEC3: {
        Eigen::Vector3d x;
        ok = r.optional(key, x, range);
        if (ok)
          for (int k = 0; k < 3; ++k) v.vec3[k] = x[k];
        break;
      }
      case EVTOL_PARAM_REAL_LIST:
        ok = r.optional(key, list_storage, range);
        break;
    }
    v.is_set = ok ? 1 : 0;
    transfer(sink, before, diags, *layer, !use_file);
  }
  for (std::size_t i = 0; i < specs.size(); ++i) {
    if (specs[i].type == EVTOL_PARAM_REAL_LIST) {
      R.values[i].list = R.lists[i].empty() ? nullptr : R.lists[i].data();
      R.values[i].list_length = R.lists[i].size();
    }
  }

  // Unknown keys, with did-you-mean over the schema (MapReader::finish wording).
  for (Layer* layer : {&scen, &veh}) {
    if (!layer->text) continue;
    std::vector<std::string> reported;
    if (layer->file) {
      for (const auto& s : specs) layer->file->accept(s.key);
      const std::size_t before = layer->file_diags.size();
      layer->file->finish();
      for (std::size_t i = before; i < layer->file_diags.size(); ++i) {
        const Diagnostic& d = layer->file_diags.items()[i];
        const std::string prefix = layer->file->path().empty() ? "" : layer->file->path() + ".";
        const std::string k = d.key_path.substr(std::min(prefix.size(), d.key_path.size()));
        if (!layer->text->has(k)) continue;  // not in the text any more (cannot happen with --set)
        reported.push_back(k);
        Diagnostic copy = d;
        copy.message = "parameter of " + who + ": " + copy.message;
        diags.add(std::move(copy));
      }
    }
    for (const auto& s : specs) layer->text->accept(s.key);
    const std::size_t before = layer->text_diags.size();
    layer->text->finish();
    DiagnosticList fresh;
    for (std::size_t i = before; i < layer->text_diags.size(); ++i) {
      const Diagnostic& d = layer->text_diags.items()[i];
      if (std::find(reported.begin(), reported.end(), d.key_path) != reported.end()) continue;
      Diagnostic copy = d;
      copy.message = "parameter of " + who + ": " + copy.message;
      fresh.add(std::move(copy));
    }
    transfer(fresh, 0, diags, *layer, true);
  }

  diags.throw_if_any();
  R.c.struct_size = sizeof(evtol_params);
  R.c.count = R.values.size();
  R.c.values = R.values.empty() ? nullptr : R.values.data();
  return result;
}

}  // namespace evtol::plugin
