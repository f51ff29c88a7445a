#pragma once
// Errors of the engine. User-input errors carry file:line:column and the key path; they are
// collected (up to a cap) and thrown once as ConfigError. Physics failures are PhysicsError.
// Rule (Drake): throw for errors; catch only in main(), at the plugin C seam and in tests.
#include <stdexcept>
#include <string>
#include <vector>

namespace evtol {

/// A place in a user file. line and column are 1-based; 0 means unknown.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  /// "file:line:col", "file:line", "file" or "" depending on what is known.
  [[nodiscard]] std::string str() const;
};

/// One problem found in a user input.
struct Diagnostic {
  SourceLocation where;
  std::string key_path;  ///< e.g. "rotors[2].axis"; empty if the problem is not about one key
  std::string message;   ///< what is wrong and what was expected
  /// Compiler-style: "file:line:col: error: key.path: message".
  [[nodiscard]] std::string format() const;
};

/// Collects diagnostics so that all errors of a file are reported at once (SU2 style).
class DiagnosticList {
 public:
  static constexpr std::size_t kMaxErrors = 50;
  void add(Diagnostic d);
  void add(SourceLocation where, std::string key_path, std::string message);
  void append(const DiagnosticList& other);
  [[nodiscard]] bool empty() const { return items_.empty(); }
  [[nodiscard]] std::size_t size() const { return items_.size(); }
  [[nodiscard]] const std::vector<Diagnostic>& items() const { return items_; }
  /// Throws ConfigError with every collected diagnostic if there is any.
  void throw_if_any() const;

 private:
  std::vector<Diagnostic> items_;
  bool truncated_ = false;
};

/// Bad user input (YAML, meshes, CSV, flags, plugins). what() lists every diagnostic, one a line.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<Diagnostic> diagnostics);
  ConfigError(SourceLocation where, std::string key_path, std::string message);
  [[nodiscard]] const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// A failure while running that is not the user's input (I/O, plugin runtime errors).
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A broken physical state (NaN, negative density or pressure): the run stops with where and when.
class PhysicsError : public RuntimeError {
 public:
  using RuntimeError::RuntimeError;
};

}  // namespace evtol
