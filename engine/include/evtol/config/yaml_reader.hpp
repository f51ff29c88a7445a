#pragma once
// Typed, located reading of YAML mappings. yaml-cpp stays behind this header (pimpl): the rest
// of the engine sees only MapReader. Every problem becomes a Diagnostic with file:line:col and the
// full key path; problems are collected, and the caller throws once (DiagnosticList::throw_if_any).
//
//   auto doc = YamlDocument::load_file("vehicle.yaml");
//   MapReader r = doc.root_map(diags);
//   r.required("mass_kg", mass, Range::positive());
//   r.optional("passengers", passengers, Range::at_least(0));
//   r.finish();   // unknown keys -> "unknown key 'mas_kg' (did you mean 'mass_kg'?)"
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "evtol/core/error.hpp"

namespace evtol::config {

/// Numeric range check for scalars and every component of vectors.
struct Range {
  std::optional<double> min, max;
  bool min_exclusive = false, max_exclusive = false;
  static Range any() { return {}; }
  static Range positive() { return Range{0.0, std::nullopt, true, false}; }
  static Range non_negative() { return Range{0.0, std::nullopt, false, false}; }
  static Range at_least(double v) { return Range{v, std::nullopt, false, false}; }
  static Range closed(double lo, double hi) { return Range{lo, hi, false, false}; }
  /// "" if v is inside; otherwise the reason, e.g. "must be > 0, got -1".
  [[nodiscard]] std::string check(double v) const;
};

class MapReader;

/// One YAML file (or string) loaded with positions kept. Syntax errors throw ConfigError.
class YamlDocument {
 public:
  static YamlDocument load_file(const std::filesystem::path& path);
  static YamlDocument load_string(const std::string& text, const std::string& name);
  YamlDocument(YamlDocument&&) noexcept;
  YamlDocument& operator=(YamlDocument&&) noexcept;
  ~YamlDocument();

  /// Reader of the top-level mapping; a non-mapping root is reported into `diags`.
  [[nodiscard]] MapReader root_map(DiagnosticList& diags) const;
  [[nodiscard]] const std::string& file() const;
  /// Applies an override "a.b[2].c=value" (value parsed as YAML) before reading. Throws
  /// ConfigError naming the override if the path runs through a non-mapping.
  void set(const std::string& assignment);
  /// The document as YAML text (after overrides).
  [[nodiscard]] std::string dump() const;

  struct Impl;

 private:
  explicit YamlDocument(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// A view of one YAML mapping with its file, key path and a shared diagnostic list.
class MapReader {
 public:
  MapReader(const MapReader&);
  MapReader& operator=(const MapReader&);
  ~MapReader();

  // Required keys: a missing key is reported at this mapping's position. Return true if read.
  bool required(std::string_view key, double& out, const Range& range = {});
  bool required(std::string_view key, int& out, const Range& range = {});
  bool required(std::string_view key, bool& out);
  bool required(std::string_view key, std::string& out);
  bool required(std::string_view key, Eigen::Vector3d& out, const Range& range = {});
  bool required(std::string_view key, Eigen::Vector4d& out, const Range& range = {});
  bool required(std::string_view key, Eigen::Matrix3d& out);  ///< 3x3 list of lists or [xx,yy,zz]
  bool required(std::string_view key, std::vector<double>& out, const Range& range = {});
  bool required(std::string_view key, std::vector<std::string>& out);
  bool required(std::string_view key, std::vector<Eigen::Vector3d>& out, const Range& range = {});

  // Optional keys: `out` keeps its default if absent. Return true if present and read.
  bool optional(std::string_view key, double& out, const Range& range = {});
  bool optional(std::string_view key, int& out, const Range& range = {});
  bool optional(std::string_view key, bool& out);
  bool optional(std::string_view key, std::string& out);
  bool optional(std::string_view key, Eigen::Vector3d& out, const Range& range = {});
  bool optional(std::string_view key, Eigen::Vector4d& out, const Range& range = {});
  bool optional(std::string_view key, Eigen::Matrix3d& out);
  bool optional(std::string_view key, std::vector<double>& out, const Range& range = {});
  bool optional(std::string_view key, std::vector<std::string>& out);
  bool optional(std::string_view key, std::vector<Eigen::Vector3d>& out, const Range& range = {});

  /// A string that must be one of `choices`; the error lists them (with a did-you-mean).
  bool required_enum(std::string_view key, std::string& out, const std::vector<std::string>& choices);
  bool optional_enum(std::string_view key, std::string& out, const std::vector<std::string>& choices);

  /// A file path, resolved against the folder of the file that names it. Checks existence if asked.
  bool required_path(std::string_view key, std::filesystem::path& out, bool must_exist = true);
  bool optional_path(std::string_view key, std::filesystem::path& out, bool must_exist = true);

  /// Nested mapping. Missing (required) or wrong type is reported; the returned reader is then
  /// empty (reads report nothing further and keep defaults).
  MapReader map(std::string_view key);
  std::optional<MapReader> optional_map(std::string_view key);
  /// A sequence of mappings (e.g. rotors). Reports a missing key only if `required`.
  std::vector<MapReader> list_of_maps(std::string_view key, bool required = true);

  [[nodiscard]] bool has(std::string_view key) const;
  [[nodiscard]] std::vector<std::string> keys() const;
  /// "mapping", "sequence", "scalar", "null" or "missing".
  [[nodiscard]] std::string kind_of(std::string_view key) const;
  /// Marks a key as used without reading it (e.g. handled elsewhere).
  void accept(std::string_view key);
  /// YAML text of one value (for pass-through, e.g. plugin parameters in resolved output).
  [[nodiscard]] std::string dump(std::string_view key) const;

  /// Reports every key not read or accepted: "unknown key 'x' (did you mean 'y'?); expected one of ...".
  void finish();

  [[nodiscard]] SourceLocation where() const;                  ///< this mapping
  [[nodiscard]] SourceLocation where(std::string_view key) const;  ///< a key's value (or this mapping)
  [[nodiscard]] std::string path() const;                      ///< "rotors[2]"
  [[nodiscard]] std::string path(std::string_view key) const;  ///< "rotors[2].axis"
  [[nodiscard]] const std::string& file() const;
  [[nodiscard]] std::filesystem::path base_dir() const;  ///< folder of the file
  [[nodiscard]] bool valid() const;                      ///< false for an empty (failed) reader
  /// Reports a problem about `key` (or about the mapping if key is empty) at its position.
  void error(std::string_view key, const std::string& message) const;
  [[nodiscard]] DiagnosticList& diagnostics() const;

  struct Impl;
  explicit MapReader(std::shared_ptr<Impl> impl);

 private:
  std::shared_ptr<Impl> impl_;
};

/// Levenshtein-closest candidate within a small distance, or "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

/// Loads `file` and reads its root mapping with `read(MapReader&) -> Config`; syntax and reading
/// errors go to `diags` (the result is then partial). Config::file is set to `file`.
template <class Config, class Read>
Config load_root_map(const std::filesystem::path& file, DiagnosticList& diags, Read&& read) {
  Config c;
  c.file = file;
  try {
    const YamlDocument doc = YamlDocument::load_file(file);
    MapReader r = doc.root_map(diags);
    c = read(r);
  } catch (const ConfigError& e) {
    for (const auto& d : e.diagnostics()) diags.add(d);
  }
  return c;
}

/// load_root_map that throws one ConfigError with every diagnostic, if there is any.
template <class Config, class Read>
Config load_root_map_or_throw(const std::filesystem::path& file, Read&& read) {
  DiagnosticList diags;
  Config c = load_root_map<Config>(file, diags, std::forward<Read>(read));
  diags.throw_if_any();
  return c;
}

}  // namespace evtol::config
