#pragma once
// Output files are written atomically: to a temporary file in the same folder, then renamed,
// so a crash never leaves a half-written result in place of a good one.
#include <filesystem>
#include <string_view>

namespace evtol::io {

/// Writes `content` to `path` atomically (temp file + fsync + rename). Throws RuntimeError.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// Reads a whole text file. Throws ConfigError naming the file if it cannot be read.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace evtol::io
