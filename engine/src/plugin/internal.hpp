#pragma once
// Internals of the plugin registry shared by its translation units.
#include <spdlog/logger.h>

#include <array>
#include <deque>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "evtol/plugin/registry.hpp"

namespace evtol::plugin {

/// An open shared object; dlclose() when the last PluginInfo or instance using it goes.
class Library {
 public:
  Library(void* handle, std::filesystem::path file) : handle_(handle), file_(std::move(file)) {}
  Library(const Library&) = delete;
  Library& operator=(const Library&) = delete;
  ~Library();
  [[nodiscard]] void* handle() const { return handle_; }
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  void* handle_;
  std::filesystem::path file_;
};

struct ResolvedParams::Impl {
  std::vector<std::string> keys;
  std::vector<evtol_param_value> values;
  std::deque<std::string> strings;        // stable c_str() for values[i].string
  std::deque<std::vector<double>> lists;  // stable data() for values[i].list
  evtol_params c{};
};

/// The evtol_host handed to one instance: routes its log lines to spdlog logger "plugin.<name>".
struct HostBridge {
  explicit HostBridge(const std::string& plugin_name);
  HostBridge(const HostBridge&) = delete;
  HostBridge& operator=(const HostBridge&) = delete;
  std::string name;
  std::shared_ptr<spdlog::logger> logger;
  evtol_host host{};
};

/// What controller and metric instances share: the plugin (keeps its library loaded), the request,
/// the parameter buffers, the host bridge and the plugin's instance pointer.
struct InstanceCommon {
  InstanceCommon() = default;
  InstanceCommon(const InstanceCommon&) = delete;
  InstanceCommon& operator=(const InstanceCommon&) = delete;
  ~InstanceCommon();
  /// Creates the instance through descriptor->create(); ConfigError at the request on failure.
  void create(const evtol_vehicle_info* vehicle);
  /// Throws the engine error for a non-OK status of `operation`, with the plugin's message.
  [[noreturn]] void fail(evtol_status status, const std::string& operation) const;
  [[nodiscard]] std::string label() const;  ///< "controller 'x' (file)"

  PluginInfo info;
  config::PluginRequest request;
  std::unique_ptr<ResolvedParams> params;
  std::unique_ptr<HostBridge> host;
  std::unique_ptr<VehicleInfo> owned_vehicle;
  void* self = nullptr;
  mutable std::array<char, 4096> err{};
};

struct ControllerInstance::Impl : InstanceCommon {
  const evtol_controller_vtable* vt = nullptr;
};

struct MetricInstance::Impl : InstanceCommon {
  const evtol_metric_vtable* vt = nullptr;
};

struct Registry::Impl {
  std::vector<PluginInfo> plugins;
  std::vector<RefusedFile> refused;
  std::vector<SearchDir> searched;
  std::vector<std::string> loaded_files;  // canonical paths already handled
};

}  // namespace evtol::plugin
