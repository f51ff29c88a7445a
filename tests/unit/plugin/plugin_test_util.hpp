#pragma once
// Helpers of the plugin tests: temp folders, requests built from a scenario file the way the
// scenario loader builds them (params kept as YAML text, positions of `type:` and `params:`).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "evtol/config/scenario.hpp"
#include "evtol/config/yaml_reader.hpp"
#include "evtol/plugin/registry.hpp"

namespace evtol::plugin::testing {

inline std::filesystem::path test_plugin_dir(const std::string& group) {
  return std::filesystem::path(EVTOL_BINARY_DIR) / "test_plugins" / group;
}

inline std::vector<SearchDir> dirs(std::initializer_list<std::string> groups) {
  std::vector<SearchDir> out;
  for (const auto& g : groups) out.push_back(SearchDir{test_plugin_dir(g), "test"});
  return out;
}

/// A fresh folder under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("evtol_plugin_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p;
  }

 private:
  std::filesystem::path path_;
};

/// What the scenario loader produces for `<section>` (e.g. "controller" or "metrics[1]").
inline config::PluginRequest request_from_file(const std::filesystem::path& file,
                                               const std::string& section) {
  auto doc = config::YamlDocument::load_file(file);
  DiagnosticList diags;
  config::MapReader root = doc.root_map(diags);
  std::optional<config::MapReader> m;
  if (const auto b = section.find('['); b != std::string::npos) {
    const int i = std::stoi(section.substr(b + 1));
    m = root.list_of_maps(section.substr(0, b))[static_cast<std::size_t>(i)];
  } else {
    m = root.map(section);
  }
  config::PluginRequest r;
  m->required("type", r.type);
  r.where = m->where("type");
  r.params_yaml = m->has("params") ? m->dump("params") : "{}";
  r.params_where = m->has("params") ? m->where("params") : m->where();
  r.key_path = section;
  EXPECT_TRUE(diags.empty());
  return r;
}

inline config::PluginRequest request(const std::string& type, const std::string& params = "{}",
                                     const std::string& key_path = "controller") {
  config::PluginRequest r;
  r.type = type;
  r.params_yaml = params;
  r.key_path = key_path;
  r.where = SourceLocation{"inline.yaml", 3, 9};
  return r;
}

/// Message of the exception thrown by f ("" if none).
template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

}  // namespace evtol::plugin::testing
