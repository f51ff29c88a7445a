// The plugin loader and registry. Loading follows STYLE.md §3.3: one exported C entry symbol,
// dlopen(RTLD_NOW | RTLD_LOCAL) so missing symbols fail at load, dlerror() cleared before each
// call, and every descriptor checked (ABI major, struct sizes, callbacks) before it is registered.
#include "evtol/plugin/registry.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <system_error>

#include "evtol/config/yaml_reader.hpp"
#include "evtol/core/log.hpp"
#include "internal.hpp"

namespace evtol::plugin {
namespace fs = std::filesystem;

std::string kind_name(evtol_plugin_kind kind) {
  switch (kind) {
    case EVTOL_KIND_CONTROLLER:
      return "controller";
    case EVTOL_KIND_METRIC:
      return "metric";
  }
  return "kind " + std::to_string(static_cast<int>(kind));
}

std::string param_type_name(evtol_param_type type) {
  switch (type) {
    case EVTOL_PARAM_REAL:
      return "real";
    case EVTOL_PARAM_INT:
      return "int";
    case EVTOL_PARAM_BOOL:
      return "bool";
    case EVTOL_PARAM_STRING:
      return "string";
    case EVTOL_PARAM_VEC3:
      return "vec3";
    case EVTOL_PARAM_REAL_LIST:
      return "real_list";
  }
  return "type " + std::to_string(static_cast<int>(type));
}

Library::~Library() {
  if (handle_) dlclose(handle_);
}

// ------------------------------------------------------------------ search path
namespace {
const int kEngineAnchor = 0;  // an object inside the engine library, for dladdr()

std::string canonical_string(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return (ec ? fs::absolute(p) : c).lexically_normal().string();
}

/// The folder holding the engine library itself (build/lib or <prefix>/lib), or "".
fs::path engine_dir() {
  Dl_info info{};
  if (dladdr(&kEngineAnchor, &info) == 0 || !info.dli_fname) return {};
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::path(info.dli_fname), ec);
  return ec ? fs::path(info.dli_fname).parent_path() : p.parent_path();
}
}  // namespace

std::vector<SearchDir> search_path(const SearchPathOptions& o) {
  std::vector<SearchDir> out;
  std::vector<std::string> seen;
  auto add = [&](const fs::path& dir, const std::string& source) {
    if (dir.empty()) return;
    const std::string key = canonical_string(dir);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) return;
    seen.push_back(key);
    out.push_back(SearchDir{fs::path(key), source});
  };
  for (const auto& d : o.cli) add(d, o.cli_source);
  for (const auto& d : o.scenario) add(d, "scenario plugin_paths");
  if (o.use_env) {
    if (const char* env = std::getenv("EVTOL_PLUGIN_PATH")) {
      std::stringstream ss(env);
      std::string item;
      // Empty entries ("a::b", trailing ':') would mean the working directory: skipped.
      while (std::getline(ss, item, ':'))
        if (!item.empty()) add(item, "EVTOL_PLUGIN_PATH");
    }
  }
  if (o.use_default_dirs) {
    const fs::path here = engine_dir();
    const fs::path build_plugins(EVTOL_BUILD_PLUGIN_DIR);
    const bool in_build_tree = !here.empty() && canonical_string(here.parent_path()) ==
                                                    canonical_string(build_plugins.parent_path());
    if (in_build_tree) {
      add(build_plugins, "build");
    } else {
      if (!here.empty()) add(here / "evtolsim" / "plugins", "install");  // relocatable prefix
      add(fs::path(EVTOL_INSTALL_PLUGIN_DIR), "install");
    }
  }
  return out;
}

// ------------------------------------------------------------------ registry
Registry::Registry() : impl_(std::make_unique<Impl>()) {}
Registry::Registry(Registry&&) noexcept = default;
Registry& Registry::operator=(Registry&&) noexcept = default;
Registry::~Registry() = default;

const std::vector<PluginInfo>& Registry::plugins() const { return impl_->plugins; }
const std::vector<RefusedFile>& Registry::refused() const { return impl_->refused; }
const std::vector<SearchDir>& Registry::searched() const { return impl_->searched; }

void Registry::scan(const std::vector<SearchDir>& dirs) {
  auto logger = log::get("plugin");
  for (const auto& d : dirs) {
    impl_->searched.push_back(d);
    std::error_code ec;
    if (!fs::is_directory(d.dir, ec)) {
      logger->debug("plugin folder {} ({}) does not exist; skipped", d.dir.string(), d.source);
      continue;
    }
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(d.dir, ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("libevtol_", 0) == 0 && n.size() > 3 && n.compare(n.size() - 3, 3, ".so") == 0)
        files.push_back(e.path());
    }
    if (ec) logger->warn("cannot list plugin folder {}: {}", d.dir.string(), ec.message());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) load_file(f);
  }
}

namespace {
/// Checks one descriptor; returns "" if usable, else the reason.
std::string check_descriptor(const evtol_plugin_descriptor* d, std::size_t index) {
  const std::string at = "descriptor #" + std::to_string(index);
  if (!d) return at + " is NULL";
  if (d->struct_size < sizeof(evtol_plugin_descriptor))
    return at + ": struct_size " + std::to_string(d->struct_size) + " is smaller than the " +
           std::to_string(sizeof(evtol_plugin_descriptor)) + " bytes of ABI 1.0";
  const std::string who = at + " ('" + (d->name ? d->name : "?") + "')";
  if (d->abi_major != EVTOL_ABI_MAJOR)
    return who + " was built for plugin ABI " + std::to_string(d->abi_major) + "." +
           std::to_string(d->abi_minor) + "; this engine speaks ABI " +
           std::to_string(EVTOL_ABI_MAJOR) + "." + std::to_string(EVTOL_ABI_MINOR) +
           " (major versions must match)";
  if (!d->name || !*d->name) return at + " has no name";
  if (d->kind != EVTOL_KIND_CONTROLLER && d->kind != EVTOL_KIND_METRIC)
    return who + " has an unknown kind " + std::to_string(static_cast<int>(d->kind));
  if (!d->create || !d->destroy) return who + " lacks create() or destroy()";
  if (!d->vtable) return who + " has no vtable";
  if (d->kind == EVTOL_KIND_CONTROLLER) {
    const auto* vt = static_cast<const evtol_controller_vtable*>(d->vtable);
    if (vt->struct_size < sizeof(evtol_controller_vtable))
      return who + ": controller vtable struct_size " + std::to_string(vt->struct_size) +
             " is smaller than " + std::to_string(sizeof(evtol_controller_vtable));
    if (!vt->reset || !vt->update) return who + ": controller vtable lacks reset() or update()";
  } else {
    const auto* vt = static_cast<const evtol_metric_vtable*>(d->vtable);
    if (vt->struct_size < sizeof(evtol_metric_vtable))
      return who + ": metric vtable struct_size " + std::to_string(vt->struct_size) +
             " is smaller than " + std::to_string(sizeof(evtol_metric_vtable));
    if (!vt->evaluate) return who + ": metric vtable lacks evaluate()";
  }
  if (d->param_count > 0 && !d->params) return who + " declares parameters but gives no list";
  for (std::size_t i = 0; i < d->param_count; ++i) {
    const evtol_param_spec& p = d->params[i];
    if (p.struct_size < sizeof(evtol_param_spec))
      return who + ": parameter #" + std::to_string(i) + " struct_size is too small";
    if (!p.key || !*p.key) return who + ": parameter #" + std::to_string(i) + " has no key";
    if (p.type < EVTOL_PARAM_REAL || p.type > EVTOL_PARAM_REAL_LIST)
      return who + ": parameter '" + p.key + "' has an unknown type";
    for (std::size_t j = 0; j < i; ++j)
      if (std::string_view(d->params[j].key) == p.key)
        return who + ": parameter '" + p.key + "' is declared twice";
  }
  return {};
}

std::string plugin_label(evtol_plugin_kind kind, std::string_view name) {
  return kind_name(kind) + " '" + std::string(name) + "'";
}
}  // namespace

namespace {
/// Registers a list into `impl`, or returns the reason it is refused (nothing registered then).
std::string register_list(Registry::Impl& impl, const evtol_plugin_list* list,
                          const std::string& origin, const std::shared_ptr<Library>& lib,
                          std::vector<std::string>& provides) {
  if (!list)
    return "its entry " EVTOL_PLUGIN_ENTRY_SYMBOL
           "() returned NULL: the plugin cannot serve "
           "plugin ABI " +
           std::to_string(EVTOL_ABI_MAJOR) + "." + std::to_string(EVTOL_ABI_MINOR) +
           " (built for another major version?) or failed to initialise";
  if (list->struct_size < sizeof(evtol_plugin_list))
    return "its plugin list has struct_size " + std::to_string(list->struct_size) +
           ", smaller than the " + std::to_string(sizeof(evtol_plugin_list)) + " bytes of ABI 1.0";
  if (list->abi_major != EVTOL_ABI_MAJOR)
    return "it was built for plugin ABI " + std::to_string(list->abi_major) + "." +
           std::to_string(list->abi_minor) + "; this engine speaks ABI " +
           std::to_string(EVTOL_ABI_MAJOR) + "." + std::to_string(EVTOL_ABI_MINOR) +
           " (major versions must match)";
  if (list->count > 0 && !list->plugins) return "its plugin list has no entries array";
  std::vector<PluginInfo> found;
  for (std::size_t i = 0; i < list->count; ++i) {
    const evtol_plugin_descriptor* d = list->plugins[i];
    if (d && d->struct_size >= sizeof(evtol_plugin_descriptor) && d->name)
      provides.push_back(plugin_label(d->kind, d->name));
  }
  for (std::size_t i = 0; i < list->count; ++i) {
    const evtol_plugin_descriptor* d = list->plugins[i];
    if (auto why = check_descriptor(d, i); !why.empty()) return why;
    for (const auto& f : found)
      if (f.kind == d->kind && f.name == d->name)
        return "it declares " + plugin_label(d->kind, d->name) + " twice";
    for (const auto& p : impl.plugins)
      if (p.kind == d->kind && p.name == d->name)
        return "it repeats " + plugin_label(d->kind, d->name) + ", already registered from " +
               p.origin;
    PluginInfo info;
    info.kind = d->kind;
    info.name = d->name;
    info.version = d->version ? d->version : "";
    info.description = d->description ? d->description : "";
    info.origin = origin;
    info.descriptor = d;
    info.library = lib;
    found.push_back(std::move(info));
  }
  for (auto& f : found) impl.plugins.push_back(std::move(f));
  return {};
}
}  // namespace

bool Registry::load_file(const fs::path& file) {
  auto logger = log::get("plugin");
  const std::string path = canonical_string(file);
  if (std::find(impl_->loaded_files.begin(), impl_->loaded_files.end(), path) !=
      impl_->loaded_files.end())
    return true;  // the same file reached twice (e.g. through two search entries)
  impl_->loaded_files.push_back(path);
  auto refuse = [&](std::string reason, std::vector<std::string> provides = {}) {
    logger->warn("refused plugin file {}: {}", path, reason);
    impl_->refused.push_back(RefusedFile{fs::path(path), std::move(reason), std::move(provides)});
    return false;
  };
  dlerror();
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* e = dlerror();
    return refuse(std::string("it cannot be opened: ") + (e ? e : "unknown dlopen error"));
  }
  auto lib = std::make_shared<Library>(handle, fs::path(path));
  dlerror();
  void* sym = dlsym(handle, EVTOL_PLUGIN_ENTRY_SYMBOL);
  const char* sym_err = dlerror();
  if (!sym || sym_err) {
    return refuse("it lacks the entry symbol '" EVTOL_PLUGIN_ENTRY_SYMBOL
                  "' (define it with EVTOL_PLUGIN_LIBRARY(...) from <evtol/plugin/sdk.hpp>, or "
                  "export an extern \"C\" function of that name)");
  }
  auto entry = reinterpret_cast<evtol_plugin_entry_fn>(sym);
  const evtol_plugin_list* list = nullptr;
  try {
    list = entry(EVTOL_ABI_MAJOR, EVTOL_ABI_MINOR);
  } catch (...) {
    return refuse("its entry " EVTOL_PLUGIN_ENTRY_SYMBOL "() threw an exception across the C seam");
  }
  std::vector<std::string> provides;
  if (auto why = register_list(*impl_, list, path, lib, provides); !why.empty())
    return refuse(std::move(why), std::move(provides));
  logger->debug("loaded {} from {}", provides.empty() ? std::string("nothing") : provides.front(),
                path);
  return true;
}

bool Registry::add_entry(evtol_plugin_entry_fn entry, const std::string& label) {
  const std::string origin = "built-in: " + label;
  std::vector<std::string> provides;
  const evtol_plugin_list* list = entry ? entry(EVTOL_ABI_MAJOR, EVTOL_ABI_MINOR) : nullptr;
  if (auto why = register_list(*impl_, list, origin, nullptr, provides); !why.empty()) {
    log::get("plugin")->warn("refused {}: {}", origin, why);
    impl_->refused.push_back(RefusedFile{fs::path(origin), std::move(why), std::move(provides)});
    return false;
  }
  return true;
}

const PluginInfo* Registry::find(evtol_plugin_kind kind, std::string_view name) const {
  for (const auto& p : impl_->plugins)
    if (p.kind == kind && p.name == name) return &p;
  return nullptr;
}

const PluginInfo& Registry::require(evtol_plugin_kind kind,
                                    const config::PluginRequest& request) const {
  if (const PluginInfo* p = find(kind, request.type)) return *p;
  const std::string key = request.key_path.empty() ? "type" : request.key_path + ".type";
  const std::string wanted = plugin_label(kind, request.type);
  auto detected = [&](bool of_kind_only) {
    std::string s;
    for (const auto& p : impl_->plugins) {
      if (of_kind_only && p.kind != kind) continue;
      s += "\n    " + (of_kind_only ? p.name : plugin_label(p.kind, p.name)) +
           (p.version.empty() ? "" : " " + p.version) + "  (" + p.origin + ")";
    }
    return s.empty() ? std::string(" none") : s;
  };
  // A refused file that would have provided it: say which and why (gz-sim style).
  const std::string expected_file = "libevtol_" + kind_name(kind) + "_" + request.type + ".so";
  for (const auto& r : impl_->refused) {
    const bool by_name = r.file.filename().string() == expected_file;
    const bool by_decl =
        std::find(r.provides.begin(), r.provides.end(), wanted) != r.provides.end();
    if (!by_name && !by_decl) continue;
    throw ConfigError(request.where, key,
                      "cannot use " + wanted + ": the file that provides it was refused" +
                          "\n  Reason: " + r.reason + "\n  Requested: " + wanted +
                          "\n  Resolved path: " + r.file.string() +
                          "\n  Detected plugins:" + detected(false));
  }
  std::vector<std::string> names;
  for (const auto& p : impl_->plugins)
    if (p.kind == kind) names.push_back(p.name);
  std::string msg = "unknown " + wanted;
  if (auto s = config::did_you_mean(request.type, names); !s.empty())
    msg += " (did you mean '" + s + "'?)";
  msg += "\n  Detected " + kind_name(kind) + " plugins:" + detected(true);
  msg += "\n  Searched:";
  if (impl_->searched.empty()) msg += " nothing";
  for (const auto& d : impl_->searched) msg += "\n    " + d.dir.string() + "  (" + d.source + ")";
  if (!impl_->refused.empty()) {
    msg += "\n  Refused files:";
    for (const auto& r : impl_->refused) msg += "\n    " + r.file.string() + ": " + r.reason;
  }
  throw ConfigError(request.where, key, msg);
}

// ------------------------------------------------------------------ creation
ControllerInstance Registry::create_controller(const config::PluginRequest& request,
                                               const evtol_vehicle_info* vehicle,
                                               const ParamDefaults& defaults) const {
  const PluginInfo& p = require(EVTOL_KIND_CONTROLLER, request);
  auto impl = std::make_unique<ControllerInstance::Impl>();
  impl->info = p;
  impl->request = request;
  impl->params = resolve_params(p, request, defaults);
  impl->vt = static_cast<const evtol_controller_vtable*>(p.descriptor->vtable);
  impl->create(vehicle);
  return ControllerInstance(std::move(impl));
}

ControllerInstance Registry::create_controller(const config::PluginRequest& request,
                                               const config::VehicleConfig& vehicle) const {
  const PluginInfo& p = require(EVTOL_KIND_CONTROLLER, request);
  ParamDefaults defaults;
  if (auto it = vehicle.controller_defaults_yaml.find(request.type);
      it != vehicle.controller_defaults_yaml.end()) {
    defaults.yaml = it->second;
    defaults.file = vehicle.file;
  }
  auto impl = std::make_unique<ControllerInstance::Impl>();
  impl->info = p;
  impl->request = request;
  impl->params = resolve_params(p, request, defaults);
  impl->vt = static_cast<const evtol_controller_vtable*>(p.descriptor->vtable);
  impl->owned_vehicle = std::make_unique<VehicleInfo>(vehicle);
  impl->create(impl->owned_vehicle->c_info());
  return ControllerInstance(std::move(impl));
}

MetricInstance Registry::create_metric(const config::PluginRequest& request,
                                       const evtol_vehicle_info* vehicle) const {
  const PluginInfo& p = require(EVTOL_KIND_METRIC, request);
  auto impl = std::make_unique<MetricInstance::Impl>();
  impl->info = p;
  impl->request = request;
  impl->params = resolve_params(p, request, {});
  impl->vt = static_cast<const evtol_metric_vtable*>(p.descriptor->vtable);
  impl->create(vehicle);
  return MetricInstance(std::move(impl));
}

}  // namespace evtol::plugin
