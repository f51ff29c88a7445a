// Isolated-rotor grids (evtol/mesh/rotor_grid.hpp): blade edges, the mesher job, the checks.
#include "evtol/mesh/rotor_grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "evtol/core/error.hpp"
#include "evtol/core/io.hpp"
#include "evtol/core/log.hpp"
#include "evtol/mesh/grid_quality.hpp"
#include "evtol/mesh/mesher.hpp"
#include "evtol/mesh/msh_io.hpp"
#include "evtol/record/checkpoint.hpp"

namespace evtol::mesh {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// Bump when the isolated-rotor job or its sizes change in a way that invalidates cached grids.
constexpr const char* kRotorGridFormat = "evtolsim-rotor-grid-v4";  // v4: farfield_outflow

void fnv1a(std::uint64_t& h, std::string_view bytes) { h = record::fnv1a64(bytes, h); }

}  // namespace

const std::vector<std::string>& isolated_rotor_levels() {
  static const std::vector<std::string> levels = {"ci", "coarse", "medium", "fine"};
  return levels;
}

double isolated_rotor_chords_per_spacing(const std::string& level) {
  if (level == "ci") return 17.0;
  if (level == "coarse") return 25.0;
  if (level == "medium") return 35.0;
  if (level == "fine") return 50.0;
  throw ConfigError(SourceLocation{}, "--level",
                    fmt::format("unknown isolated-rotor grid level '{}'; expected one of ci "
                                "(c/17), coarse (c/25), medium (c/35), fine (c/50)",
                                level));
}

std::string IsolatedRotorSizing::canonical() const {
  return fmt::format(
      "level={} h_blade={:.17g} h_edge={:.17g} h_disk={:.17g} h_wake={:.17g} h_far={:.17g} "
      "growth={:.17g} ff_r={:.17g} ff_up={:.17g} ff_down={:.17g} angle={:.17g} "
      "min_dihedral={:.17g} "
      "below={}",
      level, h_blade_m, h_edge_m, h_disk_m, h_wake_m, h_far_m, growth, farfield_radius_m,
      farfield_above_m, farfield_below_m, classify_angle_deg, min_dihedral_deg, below_min_dihedral);
}

IsolatedRotorSizing isolated_rotor_sizing(const std::string& level, double radius_m,
                                          double chord_m) {
  if (!(radius_m > 0) || !(chord_m > 0) || chord_m >= radius_m)
    throw ConfigError(SourceLocation{}, "rotor",
                      fmt::format("isolated rotor: radius {} m and reference chord {} m must be "
                                  "positive, the chord below the radius",
                                  radius_m, chord_m));
  IsolatedRotorSizing s;
  s.level = level;
  s.h_blade_m = chord_m / isolated_rotor_chords_per_spacing(level);
  s.h_edge_m = 0.5 * s.h_blade_m;
  s.h_disk_m = 10.0 * s.h_blade_m;
  s.h_wake_m = 16.0 * s.h_blade_m;
  s.h_far_m = 60.0 * s.h_blade_m;
  s.farfield_radius_m = 4.0 * radius_m;
  s.farfield_above_m = 3.0 * radius_m;
  s.farfield_below_m = 5.0 * radius_m;
  return s;
}

std::vector<Eigen::Vector3d> blade_edge_points(const geometry::SurfaceMesh& m, double h_blade_m,
                                               double spacing_m) {
  const auto& X = m.vertices_m;
  const std::size_t nt = m.triangles.size();
  std::vector<Eigen::Vector3d> normal(nt), centroid(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& T = m.triangles[t];
    const Eigen::Vector3d n = (X[T[1]] - X[T[0]]).cross(X[T[2]] - X[T[0]]);
    normal[t] = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
    centroid[t] = (X[T[0]] + X[T[1]] + X[T[2]]) / 3.0;
  }
  // each undirected edge with its (first) two triangles
  std::map<std::pair<int, int>, std::pair<int, int>> edges;
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = m.triangles[t][k], b = m.triangles[t][(k + 1) % 3];
      auto [it, fresh] = edges.emplace(std::minmax(a, b), std::make_pair(static_cast<int>(t), -1));
      if (!fresh && it->second.second < 0) it->second.second = static_cast<int>(t);
    }
  std::vector<Eigen::Vector3d> pts;
  const double kappa_min = 1.0 / (2.0 * h_blade_m);  // turning rate [rad/m] that needs h_edge
  for (const auto& [e, tris] : edges) {
    if (tris.second < 0) continue;
    const double c = std::clamp(normal[tris.first].dot(normal[tris.second]), -1.0, 1.0);
    const double theta = std::acos(c);
    const double d = (centroid[tris.first] - centroid[tris.second]).norm();
    if (!(d > 0) || theta / d < kappa_min) continue;
    const Eigen::Vector3d p0 = X[e.first], p1 = X[e.second];
    const int n = std::max(1, static_cast<int>(std::ceil((p1 - p0).norm() / spacing_m)));
    for (int i = 0; i <= n; ++i) pts.push_back(p0 + (p1 - p0) * (static_cast<double>(i) / n));
  }
  // thin out duplicates (shared end points, parallel nearby edges) on a grid of spacing/2
  std::map<std::array<long, 3>, Eigen::Vector3d> cells;
  const double q = 0.5 * spacing_m;
  for (const auto& p : pts)
    cells.emplace(
        std::array<long, 3>{std::lround(p.x() / q), std::lround(p.y() / q), std::lround(p.z() / q)},
        p);
  std::vector<Eigen::Vector3d> out;
  out.reserve(cells.size());
  for (const auto& [k, p] : cells) out.push_back(p);
  return out;
}

IsolatedRotorGrid isolated_rotor_grid(const std::vector<geometry::SurfaceMesh>& blades,
                                      double radius_m, const IsolatedRotorSizing& s,
                                      const fs::path& dir, const std::string& name) {
  auto log = log::get("mesh");
  const auto t0 = std::chrono::steady_clock::now();
  if (blades.empty())
    throw ConfigError(SourceLocation{}, "rotor", "isolated rotor " + name + ": no blades");
  double z_max = 0.0, r_max = 0.0;
  for (const auto& b : blades) {
    const auto chk = geometry::check_surface(b);
    if (!chk.closed_and_oriented())
      throw ConfigError(
          SourceLocation{}, "rotor." + b.name,
          fmt::format("blade surface '{}' of rotor {} is not closed and consistently oriented ({} "
                      "open, {} non-manifold, {} inconsistent edges; first near ({:.4g}, {:.4g}, "
                      "{:.4g}) m)",
                      b.name, name, chk.open_edges, chk.non_manifold_edges, chk.inconsistent_edges,
                      chk.first_problem_m.x(), chk.first_problem_m.y(), chk.first_problem_m.z()));
    for (const auto& v : b.vertices_m) {
      z_max = std::max(z_max, std::abs(v.z()));
      r_max = std::max(r_max, std::hypot(v.x(), v.y()));
    }
  }
  if (r_max > 1.1 * radius_m || z_max > 0.1 * radius_m)
    throw ConfigError(SourceLocation{}, "rotor",
                      fmt::format("isolated rotor {}: the blades reach r = {:.4g} m and |z| = "
                                  "{:.4g} m, outside the disk region (1.1 R = {:.4g} m, 0.1 R)",
                                  name, r_max, z_max, 1.1 * radius_m));

  // hash: format, sizing, every blade's vertices and triangles
  std::uint64_t h = 14695981039346656037ULL;  // FNV-1a 64-bit offset basis
  fnv1a(h, kRotorGridFormat);
  fnv1a(h, s.canonical());
  fnv1a(h, name);
  for (const auto& b : blades) {
    fnv1a(h, std::string_view(reinterpret_cast<const char*>(b.vertices_m.data()),
                              b.vertices_m.size() * sizeof(Eigen::Vector3d)));
    fnv1a(h, std::string_view(reinterpret_cast<const char*>(b.triangles.data()),
                              b.triangles.size() * sizeof(b.triangles[0])));
  }
  IsolatedRotorGrid out;
  out.dir = dir;
  out.hash = fmt::format("{:016x}", h);
  const fs::path msh = dir / "grid.msh", rep = dir / "mesh_report.json";
  if (fs::exists(msh) && fs::exists(rep)) {
    try {
      const std::string text = io::read_text_file(rep);
      if (json::parse(text).value("hash", "") == out.hash) {
        out.mesh = read_msh(msh);
        out.reused = true;
        out.report_json = text;
        log->info("reusing the isolated-rotor grid in {} (hash {})", dir.string(), out.hash);
        return out;
      }
    } catch (const std::exception&) {
      // a broken report: re-mesh
    }
  }

  const fs::path work = dir / "mesher";
  fs::create_directories(work);
  json job;
  job["version"] = 1;
  job["kind"] = "isolated_rotor";
  job["level"] = s.level;
  job["growth"] = s.growth;
  job["threads"] = s.threads;
  job["classify_angle_deg"] = s.classify_angle_deg;
  job["algorithm3d"] = 10;  // HXT, as the vehicle grids
  job["binary"] = true;
  job["discrete_sampling"] = 5;  // long spanwise STL triangles: denser distance samples
  job["optimize"] = {{"min_dihedral_deg", s.min_dihedral_deg}};
  // Names relative to `work`, the mesher's folder: the job file is the same wherever it is made.
  job["out_msh"] = "grid.msh";
  job["out_report"] = "mesher_report.json";
  json files = json::array(), edge = json::array();
  std::size_t n_edge = 0;
  for (std::size_t b = 0; b < blades.size(); ++b) {
    const std::string f = fmt::format("blade_{}.stl", b);
    geometry::write_surface({blades[b]}, (work / f).string());
    files.push_back(f);
    for (const auto& p : blade_edge_points(blades[b], s.h_blade_m, s.h_edge_m)) {
      edge.push_back({p.x(), p.y(), p.z()});
      ++n_edge;
    }
  }
  const double R = radius_m;
  job["rotor"] = {
      {"name", name},
      {"blades", files},
      {"h_blade_m", s.h_blade_m},
      {"h_edge_m", s.h_edge_m},
      {"edge_points_m", edge},
      {"farfield",
       {{"radius_m", s.farfield_radius_m},
        {"z_lo_m", -s.farfield_below_m},
        {"z_hi_m", s.farfield_above_m},
        {"h_far_m", s.h_far_m}}},
      {"regions",
       {{{"radius_m", 1.15 * R}, {"z_lo_m", -0.25 * R}, {"z_hi_m", 0.1 * R}, {"h_m", s.h_disk_m}},
        {{"radius_m", 1.0 * R},
         {"z_lo_m", -1.5 * R},
         {"z_hi_m", -0.25 * R},
         {"h_m", s.h_wake_m}}}}};
  const fs::path job_path = work / "job.json";
  io::write_file_atomic(job_path, job.dump(1));
  log->info("meshing isolated rotor {} at level '{}' (h_blade {:.4g} m, {} edge points)", name,
            s.level, s.h_blade_m, n_edge);
  run_mesher_job(find_mesher_executable(), job_path, "isolated rotor " + name, true);

  RawTetMesh raw = read_msh_raw(work / "grid.msh");
  const std::size_t peeled = peel_degenerate_wall_cells(raw, "wall_" + name);
  if (peeled > 0)
    log->info("isolated-rotor grid {} ({}): {} flat cell(s) with every node on the blades peeled "
              "off (their fluid volume is zero)",
              name, s.level, peeled);
  GridQuality q = measure_grid(raw, s.min_dihedral_deg);
  require_valid_grid(q, (work / "grid.msh").string());
  const std::string below = describe_cells_below_threshold(q);
  if (!below.empty()) {
    if (s.below_min_dihedral != "warn")
      throw RuntimeError(
          fmt::format("isolated-rotor grid {} ({}) is refused: {}. The grid is "
                      "left in {}",
                      name, s.level, below, (work / "grid.msh").string()));
    log->warn("isolated-rotor grid {} ({}): {} (accepted: below_min_dihedral is warn)", name,
              s.level, below);
  }
  out.mesh = build_tet_mesh(std::move(raw), (work / "grid.msh").string());
  measure_neighbour_volume_ratio(out.mesh, q);
  // The cache holds the grid the solver gets: with cells peeled, the mesher's file still has them
  // (and a reuse reads the cache without peeling or checking again).
  if (peeled > 0)
    write_msh22(msh, out.mesh);
  else
    fs::rename(work / "grid.msh", msh);
  out.mesh_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json r;
  r["rotor"] = name;
  r["level"] = s.level;
  r["hash"] = out.hash;
  r["cells_total"] = q.cells_total;
  r["peeled_degenerate_wall_cells"] = peeled;
  r["nodes_total"] = out.mesh.n_nodes();
  r["wall_faces"] = 0;
  r["boundary_names"] = out.mesh.boundary_names;
  r["min_spacing_m"] = q.min_spacing_m;
  r["max_spacing_m"] = q.max_spacing_m;
  r["min_dihedral_deg"] = q.min_dihedral_deg;
  r["max_aspect_ratio"] = q.max_aspect_ratio;
  r["max_volume_ratio"] = q.max_volume_ratio;
  r["quality_check"] = {{"min_dihedral_deg", s.min_dihedral_deg},
                        {"below_min_dihedral", s.below_min_dihedral},
                        {"cells_below", q.cells_below_threshold},
                        {"message", below}};
  r["edge_points"] = n_edge;
  r["sizing"] = {{"h_blade_m", s.h_blade_m},
                 {"h_edge_m", s.h_edge_m},
                 {"h_disk_m", s.h_disk_m},
                 {"h_wake_m", s.h_wake_m},
                 {"h_far_m", s.h_far_m},
                 {"growth", s.growth},
                 {"farfield_radius_m", s.farfield_radius_m},
                 {"farfield_above_m", s.farfield_above_m},
                 {"farfield_below_m", s.farfield_below_m}};
  r["mesher"] = json::parse(io::read_text_file(work / "mesher_report.json"));
  r["wall_time_s"] = out.mesh_wall_s;
  std::int64_t wall = 0;
  for (std::int32_t b = 0; b < out.mesh.n_boundary_faces(); ++b)
    wall += out.mesh.boundary_names[out.mesh.boundary_face_tag[b]] == "wall_" + name;
  r["wall_faces"] = wall;
  out.report_json = r.dump(2) + "\n";
  io::write_file_atomic(rep, out.report_json);
  log->info("isolated-rotor grid {} ({}): {} cells, {} wall faces, {:.1f} s -> {}", name, s.level,
            q.cells_total, wall, out.mesh_wall_s, dir.string());
  return out;
}

}  // namespace evtol::mesh
