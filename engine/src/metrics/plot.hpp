#pragma once
// PNG figures through gnuplot (Debian package gnuplot-nox, terminal pngcairo): headless, well
// kept, no Python. One gnuplot process renders a batch of figures from a script and data files
// written into a temporary folder; each PNG is first written under a temporary name and then
// renamed into place (atomic).
#include <filesystem>
#include <string>
#include <vector>

namespace evtol::metrics::plot {

struct Line {
  std::string label;
  std::vector<double> x, y;
  bool points = false;   ///< draw points instead of lines
  bool dashed = false;
};

struct Panel {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  bool equal_axes = false;
  std::vector<Line> lines;
};

struct Figure {
  std::string stem;      ///< file name without .png
  std::string title;     ///< over the whole figure
  std::vector<Panel> panels;  ///< stacked vertically
};

/// True if `gnuplot` with the pngcairo terminal can be run.
bool available(std::string* why_not = nullptr);

/// Renders every figure into dir/<stem>.png; returns the files written. Throws RuntimeError if
/// gnuplot fails (with its message).
std::vector<std::filesystem::path> render(const std::filesystem::path& dir,
                                          const std::vector<Figure>& figures);

}  // namespace evtol::metrics::plot
