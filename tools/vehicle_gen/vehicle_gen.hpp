#pragma once
// The parametric vehicle generator: reads a spec YAML (tools/vehicle_gen/specs/*.yaml, keys in
// docs/vehicles.md) and writes a vehicle folder: vehicle.yaml (the agreed schema, every assumed
// figure commented with its reasoning) and meshes/ (closed body parts, aerofoil blades).
#include <filesystem>
#include <string>

namespace evtol::vehicle_gen {

struct Summary {
  std::filesystem::path vehicle_yaml;
  std::string text;  ///< human-readable design figures (also written as comments)
};

/// Throws ConfigError for a bad spec (file:line:col) or a layout that fails its checks.
Summary generate(const std::filesystem::path& spec_file, const std::filesystem::path& out_dir);

/// The output folder named by the spec (`output_dir`, relative to the spec file).
std::filesystem::path default_output_dir(const std::filesystem::path& spec_file);

}  // namespace evtol::vehicle_gen
