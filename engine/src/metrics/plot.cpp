#include "metrics/plot.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <random>

#include "evtol/core/error.hpp"
#include "evtol/core/io.hpp"

namespace evtol::metrics::plot {
namespace {

/// A gnuplot double-quoted string.
std::string q(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') {
      o += "\\n";
      continue;
    }
    o += c;
  }
  return o + "\"";
}

std::string run_capture(const std::string& cmd, int* status) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) {
    *status = -1;
    return "cannot start: " + cmd;
  }
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  *status = ::pclose(p);
  return out;
}

}  // namespace

bool available(std::string* why_not) {
  int st = 0;
  const std::string out =
      run_capture("gnuplot -e \"set terminal pngcairo\" 2>&1 </dev/null", &st);
  if (st != 0 || out.find("unknown") != std::string::npos) {
    if (why_not)
      *why_not = st != 0 ? "gnuplot is not installed (Debian: apt-get install gnuplot-nox)"
                         : "gnuplot has no pngcairo terminal: " + out;
    return false;
  }
  return true;
}

std::vector<std::filesystem::path> render(const std::filesystem::path& dir,
                                          const std::vector<Figure>& figures) {
  namespace fs = std::filesystem;
  std::vector<fs::path> written;
  if (figures.empty()) return written;
  fs::create_directories(dir);
  std::random_device rd;
  const fs::path tmp = dir / fmt::format(".plot-{}-{:x}", ::getpid(), rd());
  fs::create_directories(tmp);
  std::string script =
      "set encoding utf8\nset datafile missing 'nan'\nset grid\n"
      "set key outside right top box opaque noenhanced\n";
  std::vector<std::pair<fs::path, fs::path>> renames;
  int data_id = 0;
  for (const auto& f : figures) {
    const int np = static_cast<int>(std::max<std::size_t>(1, f.panels.size()));
    const int height = np == 1 ? 600 : 330 * np + 40;
    const fs::path png_tmp = tmp / (f.stem + ".png");
    script += fmt::format(
        "set terminal pngcairo size 1100,{} font 'DejaVu Sans,11' noenhanced\n"
        "set output {}\n",
        height, q(png_tmp.string()));
    if (np > 1) script += fmt::format("set multiplot layout {},1 title {}\n", np, q(f.title));
    for (const auto& p : f.panels) {
      script += "unset logscale\nset autoscale\nset size noratio\n";
      script += fmt::format("set title {} noenhanced\nset xlabel {} noenhanced\nset ylabel {} noenhanced\n",
                            q(np > 1 ? p.title : (f.title.empty() ? p.title : f.title)),
                            q(p.x_label), q(p.y_label));
      if (p.log_x) script += "set logscale x\n";
      if (p.log_y) script += "set logscale y\n";
      if (p.equal_axes) script += "set size ratio -1\n";
      std::string cmd = "plot ";
      int li = 0;
      for (const auto& l : p.lines) {
        if (l.x.empty()) continue;
        const fs::path dat = tmp / fmt::format("d{}.dat", data_id++);
        std::string body;
        body.reserve(l.x.size() * 28);
        for (std::size_t i = 0; i < l.x.size(); ++i) {
          if (!std::isfinite(l.x[i]) || !std::isfinite(l.y[i]) ||
              (p.log_x && l.x[i] <= 0.0) || (p.log_y && l.y[i] <= 0.0)) {
            body += "\n";  // a gap
            continue;
          }
          body += fmt::format("{:.9g} {:.9g}\n", l.x[i], l.y[i]);
        }
        std::ofstream(dat) << body;
        cmd += fmt::format("{}{} using 1:2 with {} lw 2 {} title {}", li++ ? ", " : "",
                           q(dat.string()), l.points ? "points pt 7 ps 0.5" : "lines",
                           l.dashed ? "dt 2" : "", q(l.label));
      }
      if (li == 0) {
        // No data: still draw an empty, labelled panel rather than failing.
        script += "set label 1 'no data' at graph 0.5, graph 0.5 center\nplot [0:1] [0:1] NaN notitle\nunset label 1\n";
      } else {
        script += cmd + "\n";
      }
    }
    if (np > 1) script += "unset multiplot\n";
    script += "unset output\n";
    renames.emplace_back(png_tmp, dir / (f.stem + ".png"));
  }
  const fs::path gp = tmp / "figures.gp";
  std::ofstream(gp) << script;
  int st = 0;
  const std::string out = run_capture(fmt::format("gnuplot '{}' 2>&1 </dev/null", gp.string()), &st);
  if (st != 0) {
    throw RuntimeError(fmt::format("gnuplot failed (status {}) on {}: {}", st, gp.string(), out));
  }
  for (const auto& [from, to] : renames) {
    if (!fs::exists(from)) continue;
    fs::rename(from, to);  // atomic within one folder
    written.push_back(to);
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  return written;
}

}  // namespace evtol::metrics::plot
