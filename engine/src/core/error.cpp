#include "evtol/core/error.hpp"

#include <sstream>

namespace evtol {

std::string SourceLocation::str() const {
  std::string s = file;
  if (line > 0) {
    s += ':';
    s += std::to_string(line);
    if (column > 0) {
      s += ':';
      s += std::to_string(column);
    }
  }
  return s;
}

std::string Diagnostic::format() const {
  std::string s = where.str();
  s += s.empty() ? "error: " : ": error: ";
  if (!key_path.empty()) s += key_path + ": ";
  s += message;
  return s;
}

void DiagnosticList::add(Diagnostic d) {
  if (items_.size() >= kMaxErrors) {
    truncated_ = true;
    return;
  }
  items_.push_back(std::move(d));
}

void DiagnosticList::add(SourceLocation where, std::string key_path, std::string message) {
  add(Diagnostic{std::move(where), std::move(key_path), std::move(message)});
}

void DiagnosticList::append(const DiagnosticList& other) {
  for (const auto& d : other.items_) add(d);
  truncated_ = truncated_ || other.truncated_;
}

void DiagnosticList::throw_if_any() const {
  if (items_.empty()) return;
  auto all = items_;
  if (truncated_) {
    Diagnostic note;  // no location, no key
    note.message = "too many errors; stopped after " + std::to_string(kMaxErrors);
    all.push_back(std::move(note));
  }
  throw ConfigError(std::move(all));
}

namespace {
std::string join(const std::vector<Diagnostic>& ds) {
  std::ostringstream os;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    if (i) os << '\n';
    os << ds[i].format();
  }
  return os.str();
}
}  // namespace

ConfigError::ConfigError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join(diagnostics)), diagnostics_(std::move(diagnostics)) {}

ConfigError::ConfigError(SourceLocation where, std::string key_path, std::string message)
    : ConfigError(std::vector<Diagnostic>{
          Diagnostic{std::move(where), std::move(key_path), std::move(message)}}) {}

}  // namespace evtol
