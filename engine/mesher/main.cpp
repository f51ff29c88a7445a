// evtolsim-mesh: builds the Moving-Computational-Domain grid of one vehicle with Gmsh.
//
//   evtolsim-mesh JOB.json
//
// The job (written by evtol::mesh::run_mesher, engine/src/mesh/mesher.cpp) names closed surfaces
// as STL files: the body parts in the body frame and, per rotor "template", the blades in the
// rotor frame (hub at origin, axis +z). Each domain is meshed in its own Gmsh model:
//   * one model per rotor template: a closed cylinder around the disk minus the blades; rotors
//     that share a template get copies of that grid moved by their hub position and axis;
//   * one model for the body domain: the outer box minus the body minus every rotor cylinder.
// Because the two sides of each rotor cylinder are different Gmsh entities in different models
// (and the body side's arcs start 0.3 rad away from the rotor side's), the interface appears
// twice, with independent, non-matching triangulations of the same cylinder: the sliding pair
// sliding_<rotor>_rotor / sliding_<rotor>_body. Each domain's cells below the job's
// optimize.min_dihedral_deg are then improved (evtol/mesh/mesher_improve.hpp: flips, interior-node
// smoothing, interior-edge splits; Gmsh 4.8's own passes -- Mesh.Optimize, "Relocate3D" -- left
// them at 1-2 degrees and Debian's build has no Netgen), with every boundary node and triangle kept
// as Gmsh made them. The domains are then written as one .msh 4.1.
// Exit codes: 0 ok, 2 bad job file, 3 Gmsh failed (the message names the domain).
#include <gmsh.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "evtol/mesh/mesher_improve.hpp"

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// A failure with the domain it happened in; turned into exit code 3.
struct MeshFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One meshed domain in its own frame: 0-based tets and named triangle groups.
struct DomainMesh {
  std::string name;  ///< "domain_body", "domain_<rotor>"
  std::vector<double> xyz;
  std::vector<std::size_t> tets;
  std::map<std::string, std::vector<std::size_t>> tris;  ///< physical name -> 3 nodes per tri
  double seconds = 0.0;
  json improve;  ///< what the quality optimisation did (empty if it was off)
};

Eigen::Vector3d vec3(const json& j) {
  return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}

/// Merges closed STL surfaces, re-parametrises them (classifySurfaces + createGeometry, the
/// recipe of DEPENDENCIES.md) and groups the resulting surfaces into connected closed shells.
std::vector<std::vector<int>> import_shells(const std::vector<std::string>& files,
                                            double angle_deg) {
  if (files.empty()) return {};
  for (const auto& f : files) gmsh::merge(f);
  gmsh::model::mesh::classifySurfaces(angle_deg * M_PI / 180.0, true, true, M_PI);
  gmsh::model::mesh::createGeometry();
  gmsh::vectorpair surfaces;
  gmsh::model::getEntities(surfaces, 2);
  // Union-find over surfaces that share a boundary curve.
  std::vector<int> parent(surfaces.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::map<int, int> curve_owner;
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    gmsh::vectorpair bnd;
    gmsh::model::getBoundary({surfaces[i]}, bnd, false, false, false);
    for (const auto& [dim, tag] : bnd) {
      const int c = std::abs(tag);
      auto [it, fresh] = curve_owner.emplace(c, static_cast<int>(i));
      if (!fresh) parent[find(static_cast<int>(i))] = find(it->second);
    }
  }
  std::map<int, std::vector<int>> shells;
  for (std::size_t i = 0; i < surfaces.size(); ++i)
    shells[find(static_cast<int>(i))].push_back(surfaces[i].second);
  std::vector<std::vector<int>> out;
  for (auto& [root, tags] : shells) out.push_back(tags);
  return out;
}

/// A closed cylinder in the geo kernel: 4 ruled lateral patches + 2 disks. Returns its surfaces
/// (lateral first). angle0_rad rotates where the arcs start, so two cylinders on the same surface
/// get different (non-matching) discretisations.
std::vector<int> geo_cylinder(const Eigen::Vector3d& hub, const Eigen::Matrix3d& rot, double radius,
                              double half_height, double angle0_rad) {
  const Eigen::Vector3d u = rot.col(0), v = rot.col(1), a = rot.col(2);
  int pts[2][4];
  int centre[2];
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector3d c = hub + (s == 0 ? -half_height : half_height) * a;
    centre[s] = gmsh::model::geo::addPoint(c.x(), c.y(), c.z());
    for (int k = 0; k < 4; ++k) {
      const double th = angle0_rad + k * M_PI / 2.0;
      const Eigen::Vector3d p = c + radius * (std::cos(th) * u + std::sin(th) * v);
      pts[s][k] = gmsh::model::geo::addPoint(p.x(), p.y(), p.z());
    }
  }
  int arc[2][4], line[4];
  for (int s = 0; s < 2; ++s)
    for (int k = 0; k < 4; ++k)
      arc[s][k] = gmsh::model::geo::addCircleArc(pts[s][k], centre[s], pts[s][(k + 1) % 4]);
  for (int k = 0; k < 4; ++k) line[k] = gmsh::model::geo::addLine(pts[0][k], pts[1][k]);
  std::vector<int> surf;
  for (int k = 0; k < 4; ++k) {
    const int loop =
        gmsh::model::geo::addCurveLoop({arc[0][k], line[(k + 1) % 4], -arc[1][k], -line[k]});
    surf.push_back(gmsh::model::geo::addSurfaceFilling({loop}));
  }
  for (int s = 0; s < 2; ++s) {
    const int loop = gmsh::model::geo::addCurveLoop({arc[s][0], arc[s][1], arc[s][2], arc[s][3]});
    surf.push_back(gmsh::model::geo::addPlaneSurface({loop}));
  }
  return surf;
}

/// Axis-aligned box [lo, hi] in the geo kernel; returns its 6 surfaces.
std::vector<int> geo_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  int p[8];
  for (int i = 0; i < 8; ++i)
    p[i] = gmsh::model::geo::addPoint((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                                      (i & 4) ? hi.z() : lo.z());
  std::map<std::pair<int, int>, int> lines;  // one line per box edge, shared by two faces
  auto edge = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto it = lines.find(key);
    if (it == lines.end())
      it = lines.emplace(key, gmsh::model::geo::addLine(p[key.first], p[key.second])).first;
    return a < b ? it->second : -it->second;
  };
  auto face = [&](int a, int b, int c, int d) {
    return gmsh::model::geo::addPlaneSurface(
        {gmsh::model::geo::addCurveLoop({edge(a, b), edge(b, c), edge(c, d), edge(d, a)})});
  };
  return {face(0, 1, 3, 2), face(4, 6, 7, 5), face(0, 4, 5, 1),
          face(2, 3, 7, 6), face(0, 2, 6, 4), face(1, 5, 7, 3)};
}

/// Distance-to-surfaces + Threshold size field: h_min on the surfaces, growing linearly with slope
/// (growth - 1) -- a geometric growth h_{k+1} = growth * h_k between neighbouring cells -- to
/// h_max. `sampling` is Gmsh 4.8's NumPointsPerCurve: the point cloud the distance is computed to.
/// Gmsh samples every triangle of a discrete (STL) surface with ~sampling^2 / 2 points, so a body
/// of 36 k STL triangles at the default 20 made a 7.6 M point cloud and the dodecarotor's body
/// domain never got past the size field (minutes, > 3 GB, then exit 1). Discrete surfaces use a
/// low sampling (their STL triangles are already finer than h_min); analytic ones the default.
int threshold_field(const std::vector<int>& surfaces, double h_min, double h_max, double growth,
                    int sampling = 20) {
  namespace f = gmsh::model::mesh::field;
  const int d = f::add("Distance");
  f::setNumbers(d, "SurfacesList", std::vector<double>(surfaces.begin(), surfaces.end()));
  f::setNumber(d, "NumPointsPerCurve", sampling);
  const int t = f::add("Threshold");
  f::setNumber(t, "InField", d);
  f::setNumber(t, "SizeMin", h_min);
  f::setNumber(t, "SizeMax", h_max);
  f::setNumber(t, "DistMin", 0.0);
  f::setNumber(t, "DistMax", std::max(h_max - h_min, 0.0) / std::max(growth - 1.0, 1e-3));
  return t;
}

/// Meshes the current model in 3-D and extracts it, with `groups` naming surface entities.
DomainMesh extract_current(const std::string& name,
                           const std::map<std::string, std::vector<int>>& groups) {
  DomainMesh dm;
  dm.name = name;
  std::vector<std::size_t> node_tags;
  std::vector<double> coord, param;
  gmsh::model::mesh::getNodes(node_tags, coord, param, -1, -1, true, false);
  std::size_t max_tag = 0;
  for (auto t : node_tags) max_tag = std::max(max_tag, t);
  std::vector<std::size_t> slot(max_tag + 1, static_cast<std::size_t>(-1));
  for (std::size_t i = 0; i < node_tags.size(); ++i) slot[node_tags[i]] = i;
  std::vector<std::size_t> elem_tags, elem_nodes;
  gmsh::model::mesh::getElementsByType(4, elem_tags, elem_nodes, -1);
  if (elem_tags.empty()) throw MeshFailure(name + ": Gmsh produced no tetrahedra");
  // Keep only the nodes the tets use (0-based, compact).
  std::vector<std::size_t> local(node_tags.size(), static_cast<std::size_t>(-1));
  auto map_node = [&](std::size_t tag) {
    const std::size_t i = slot.at(tag);
    if (local[i] == static_cast<std::size_t>(-1)) {
      local[i] = dm.xyz.size() / 3;
      dm.xyz.insert(dm.xyz.end(), {coord[3 * i], coord[3 * i + 1], coord[3 * i + 2]});
    }
    return local[i];
  };
  dm.tets.reserve(elem_nodes.size());
  for (std::size_t e = 0; e < elem_tags.size(); ++e) {
    std::size_t n[4];
    for (int k = 0; k < 4; ++k) n[k] = map_node(elem_nodes[4 * e + k]);
    // Positive orientation: (x1-x0).((x2-x0)x(x3-x0)) > 0, else swap two nodes.
    auto P = [&](std::size_t i) {
      return Eigen::Vector3d(dm.xyz[3 * i], dm.xyz[3 * i + 1], dm.xyz[3 * i + 2]);
    };
    if ((P(n[1]) - P(n[0])).dot((P(n[2]) - P(n[0])).cross(P(n[3]) - P(n[0]))) < 0)
      std::swap(n[2], n[3]);
    dm.tets.insert(dm.tets.end(), {n[0], n[1], n[2], n[3]});
  }
  for (const auto& [group, surfaces] : groups) {
    auto& out = dm.tris[group];
    for (int s : surfaces) {
      std::vector<std::size_t> et, en;
      gmsh::model::mesh::getElementsByType(2, et, en, s);
      for (auto tag : en) {
        const std::size_t i = slot.at(tag);
        if (local[i] == static_cast<std::size_t>(-1))
          throw MeshFailure(name + ": a triangle of " + group +
                            " is not a face of any tetrahedron");
        out.push_back(local[i]);
      }
    }
  }
  return dm;
}

/// Largest aspect ratio of the domain's cells (evtol::mesh::tet_shape, as mesh_report.json).
double max_aspect_ratio(const DomainMesh& dm) {
  double worst = 0.0;
  for (std::size_t t = 0; t < dm.tets.size(); t += 4) {
    Eigen::Vector3d p[4];
    for (int k = 0; k < 4; ++k)
      p[k] = {dm.xyz[3 * dm.tets[t + k]], dm.xyz[3 * dm.tets[t + k] + 1],
              dm.xyz[3 * dm.tets[t + k] + 2]};
    worst = std::max(worst, evtol::mesh::tet_shape(p).aspect_ratio);
  }
  return worst;
}

/// Sliver removal on one extracted domain (evtol/mesh/mesher_improve.hpp): cells under the job's
/// min_dihedral_deg are flipped, their interior nodes smoothed or an interior edge split; boundary
/// nodes and triangles stay exactly as Gmsh made them (checked here for the sliding interface).
void improve_domain(const json& job, DomainMesh& dm) {
  const auto t0 = Clock::now();
  evtol::mesh::TetImproveOptions o;
  o.min_dihedral_deg = job.value("optimize", json::object()).value("min_dihedral_deg", 3.0);
  if (o.min_dihedral_deg <= 0.0) return;
  std::vector<std::size_t> bnd;
  for (const auto& [name, tri] : dm.tris) bnd.insert(bnd.end(), tri.begin(), tri.end());
  std::vector<double> before;
  for (const auto& [name, tri] : dm.tris)
    for (auto n : tri)
      before.insert(before.end(), {dm.xyz[3 * n], dm.xyz[3 * n + 1], dm.xyz[3 * n + 2]});
  const double ar_before = max_aspect_ratio(dm);
  const auto s = evtol::mesh::improve_tets(dm.xyz, dm.tets, bnd, o);
  std::size_t k = 0;
  for (const auto& [name, tri] : dm.tris)
    for (auto n : tri)
      for (int c = 0; c < 3; ++c, ++k)
        if (dm.xyz[3 * n + c] != before[k])
          throw MeshFailure(dm.name + ": the quality optimisation moved a node of " + name);
  dm.improve = {{"min_dihedral_deg", o.min_dihedral_deg},
                {"tets_before", s.tets_before},
                {"tets_after", s.tets_after},
                {"nodes_before", s.nodes_before},
                {"nodes_after", s.nodes_after},
                {"min_dihedral_before_deg", s.min_dihedral_before_deg},
                {"min_dihedral_after_deg", s.min_dihedral_after_deg},
                {"cells_below_before", s.below_before},
                {"cells_below_after", s.below_after},
                {"face_flips", s.face_flips},
                {"edge_removals", s.edge_removals},
                {"smoothed_nodes", s.smoothed_nodes},
                {"edge_splits", s.edge_splits},
                {"max_aspect_ratio_before", ar_before},
                {"max_aspect_ratio_after", max_aspect_ratio(dm)},
                {"passes", s.passes},
                {"seconds", seconds_since(t0)}};
}

void set_common_options(const json& job) {
  // Gmsh's own errors always reach the log (the engine shows its tail); details only if verbose.
  gmsh::option::setNumber("General.Terminal", 1);
  gmsh::option::setNumber("General.Verbosity", job.value("verbose", false) ? 5 : 1);
  gmsh::option::setNumber("General.NumThreads", job.value("threads", 1));
  gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  gmsh::option::setNumber("Mesh.Algorithm", 6);  // Frontal-Delaunay surfaces
  gmsh::option::setNumber("Mesh.Algorithm3D", job.value("algorithm3d", 10));  // 10 = HXT
  gmsh::option::setNumber("Mesh.Optimize", 1);
  gmsh::option::setNumber("Mesh.RandomSeed", 1);
}

/// The rotor sub-domain of one template, in the rotor frame (hub at origin, axis +z).
DomainMesh mesh_rotor_template(const json& job, const json& tpl) {
  const auto t0 = Clock::now();
  gmsh::model::add("rotor_template_" + std::to_string(tpl.at("index").get<int>()));
  set_common_options(job);
  const double angle = job.value("classify_angle_deg", 40.0);
  const auto shells = import_shells(tpl.at("blades").get<std::vector<std::string>>(), angle);
  const double R = tpl.at("radius_m"), hh = tpl.at("half_height_m");
  const auto cyl = geo_cylinder(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity(), R, hh, 0.0);
  std::vector<int> loops = {gmsh::model::geo::addSurfaceLoop(cyl)};
  std::vector<int> blade_surfaces;
  for (const auto& s : shells) {
    loops.push_back(gmsh::model::geo::addSurfaceLoop(s));
    blade_surfaces.insert(blade_surfaces.end(), s.begin(), s.end());
  }
  gmsh::model::geo::addVolume(loops);
  gmsh::model::geo::synchronize();
  const double h_blade = tpl.at("h_blade_m"), h_iface = tpl.at("h_interface_m");
  const int fld = threshold_field(blade_surfaces, h_blade, h_iface, job.at("growth"),
                                  job.value("discrete_sampling", 3));
  gmsh::model::mesh::field::setAsBackgroundMesh(fld);
  gmsh::option::setNumber("Mesh.MeshSizeMax", h_iface);
  gmsh::model::mesh::generate(3);
  DomainMesh dm = extract_current("rotor", {{"blades", blade_surfaces}, {"interface", cyl}});
  improve_domain(job, dm);
  gmsh::model::remove();
  dm.seconds = seconds_since(t0);
  return dm;
}

Eigen::Matrix3d rot_of(const json& r) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r.at("rot").at(3 * i + j).get<double>();
  return m;
}

/// Where the body side's arcs start. Not a rational fraction of a quarter turn: with the former
/// 45 degrees, an even number of equal segments per quarter arc put every circle node of the two
/// sides at the same place (the sides were then not "non-matching" along their rims).
constexpr double kBodySideArcStart_rad = 0.3;

DomainMesh mesh_body_domain(const json& job) {
  const auto t0 = Clock::now();
  gmsh::model::add("body_domain");
  set_common_options(job);
  const auto& body = job.at("body");
  const auto shells = import_shells(body.at("surfaces").get<std::vector<std::string>>(),
                                    job.value("classify_angle_deg", 40.0));
  const auto box = geo_box(vec3(job.at("box").at("lo")), vec3(job.at("box").at("hi")));
  std::vector<int> loops = {gmsh::model::geo::addSurfaceLoop(box)};
  std::vector<int> body_surfaces;
  for (const auto& s : shells) {
    loops.push_back(gmsh::model::geo::addSurfaceLoop(s));
    body_surfaces.insert(body_surfaces.end(), s.begin(), s.end());
  }
  std::map<std::string, std::vector<int>> groups;
  const auto& templates = job.at("rotor_templates");
  const bool zones = job.value("rotor_zones", true);
  for (const auto& r : job.at("rotors")) {
    if (!zones) break;  // rotor regions are plain fluid (actuator disks)
    const auto& tpl = templates.at(r.at("template").get<int>());
    const auto cyl = geo_cylinder(vec3(r.at("hub_m")), rot_of(r), tpl.at("radius_m"),
                                  tpl.at("half_height_m"), kBodySideArcStart_rad);
    loops.push_back(gmsh::model::geo::addSurfaceLoop(cyl));
    groups["sliding_" + r.at("name").get<std::string>() + "_body"] = cyl;
  }
  gmsh::model::geo::addVolume(loops);
  gmsh::model::geo::synchronize();
  groups["farfield"] = box;
  groups["wall_body"] = body_surfaces;

  namespace f = gmsh::model::mesh::field;
  const double growth = job.at("growth"), h_far = job.at("box").at("h_far_m");
  std::vector<double> parts;
  if (!body_surfaces.empty())
    parts.push_back(threshold_field(body_surfaces, body.at("h_wall_m"), h_far, growth,
                                    job.value("discrete_sampling", 3)));
  // Interface refinement around each rotor cylinder, analytic: nested Cylinder fields (band k
  // reaches d_k = h_iface (1.5^k - 1) / (growth - 1) beyond the cylinder and has the size
  // h_iface 1.5^(k-1) of its inner edge, so the size never exceeds h_iface + (growth - 1) d).
  // A Distance field on these geo surfaces made Gmsh 4.8 sample them into a point cloud of
  // millions of points (> 2.5 GB and minutes for the 12 dodecarotor cylinders).
  for (const auto& r : job.at("rotors")) {
    const auto& tpl = templates.at(r.at("template").get<int>());
    const double R = tpl.at("radius_m"), hh = tpl.at("half_height_m");
    const double h_iface = tpl.at("h_interface_m");
    const Eigen::Vector3d a = rot_of(r).col(2), c = vec3(r.at("hub_m"));
    double h_band = h_iface;
    for (int k = 1; h_band < h_far && k < 40; ++k) {
      const double d = h_iface * (std::pow(1.5, k) - 1.0) / std::max(growth - 1.0, 1e-3);
      const int cf = f::add("Cylinder");
      f::setNumber(cf, "Radius", R + d);
      f::setNumber(cf, "VIn", h_band);
      f::setNumber(cf, "VOut", h_far);
      f::setNumber(cf, "XCenter", c.x());
      f::setNumber(cf, "YCenter", c.y());
      f::setNumber(cf, "ZCenter", c.z());
      f::setNumber(cf, "XAxis", (hh + d) * a.x());
      f::setNumber(cf, "YAxis", (hh + d) * a.y());
      f::setNumber(cf, "ZAxis", (hh + d) * a.z());
      parts.push_back(cf);
      h_band *= 1.5;
    }
  }
  // Wake refinement: a cylinder of size h_wake below each disk (thrust along +axis pushes air
  // along -axis), centred wake_length/2 + half_height below the hub.
  for (const auto& r : job.at("rotors")) {
    const auto& w = r.at("wake");
    if (w.at("length_m").get<double>() <= 0) continue;
    const auto& tpl = templates.at(r.at("template").get<int>());
    const Eigen::Vector3d a = rot_of(r).col(2);
    const double half = 0.5 * w.at("length_m").get<double>();
    const Eigen::Vector3d c =
        vec3(r.at("hub_m")) - (half + tpl.at("half_height_m").get<double>()) * a;
    const int cf = f::add("Cylinder");
    f::setNumber(cf, "Radius", w.at("radius_m"));
    f::setNumber(cf, "VIn", w.at("h_m"));
    f::setNumber(cf, "VOut", h_far);
    f::setNumber(cf, "XCenter", c.x());
    f::setNumber(cf, "YCenter", c.y());
    f::setNumber(cf, "ZCenter", c.z());
    f::setNumber(cf, "XAxis", half * a.x());
    f::setNumber(cf, "YAxis", half * a.y());
    f::setNumber(cf, "ZAxis", half * a.z());
    parts.push_back(cf);
  }
  int bg;
  if (parts.empty()) {
    bg = f::add("MathEval");
    f::setString(bg, "F", std::to_string(h_far));
  } else {
    bg = f::add("Min");
    f::setNumbers(bg, "FieldsList", parts);
  }
  f::setAsBackgroundMesh(bg);
  gmsh::option::setNumber("Mesh.MeshSizeMax", h_far);
  gmsh::model::mesh::generate(3);
  DomainMesh dm = extract_current("domain_body", groups);
  improve_domain(job, dm);
  gmsh::model::remove();
  dm.seconds = seconds_since(t0);
  return dm;
}

/// An isolated rotor (job kind "isolated_rotor", evtol/mesh/rotor_grid.hpp): one domain, a
/// cylindrical far field about the rotor axis (+z, hub at the origin) minus the blades, for a
/// steady solution in the blade frame (the whole domain turns with the blades). Sizes: a
/// Threshold on the blade surfaces (h_blade), one on the distance to the blades' sharp and
/// strongly curved edges sampled as points (h_edge: leading and trailing edges, tip), and
/// Cylinder regions (rotor disk, wake); everything grows with the job's growth up to h_far.
DomainMesh mesh_isolated_rotor(const json& job) {
  const auto t0 = Clock::now();
  const auto& rot = job.at("rotor");
  const std::string name = rot.at("name");
  gmsh::model::add("isolated_rotor");
  set_common_options(job);
  const auto shells = import_shells(rot.at("blades").get<std::vector<std::string>>(),
                                    job.value("classify_angle_deg", 40.0));
  if (shells.empty()) throw MeshFailure("isolated rotor " + name + ": no blade surfaces");
  const auto& ff = rot.at("farfield");
  const double z_lo = ff.at("z_lo_m"), z_hi = ff.at("z_hi_m");
  const auto outer = geo_cylinder(Eigen::Vector3d(0.0, 0.0, 0.5 * (z_lo + z_hi)),
                                  Eigen::Matrix3d::Identity(), ff.at("radius_m"),
                                  0.5 * (z_hi - z_lo), 0.0);
  std::vector<int> loops = {gmsh::model::geo::addSurfaceLoop(outer)};
  std::vector<int> blade_surfaces;
  for (const auto& s : shells) {
    loops.push_back(gmsh::model::geo::addSurfaceLoop(s));
    blade_surfaces.insert(blade_surfaces.end(), s.begin(), s.end());
  }
  gmsh::model::geo::addVolume(loops);
  std::vector<double> edge_points;
  for (const auto& p : rot.value("edge_points_m", json::array()))
    edge_points.push_back(gmsh::model::geo::addPoint(p.at(0), p.at(1), p.at(2)));
  gmsh::model::geo::synchronize();

  namespace f = gmsh::model::mesh::field;
  const double growth = job.at("growth"), h_far = ff.at("h_far_m");
  std::vector<double> parts;
  parts.push_back(threshold_field(blade_surfaces, rot.at("h_blade_m"), h_far, growth,
                                  job.value("discrete_sampling", 3)));
  if (!edge_points.empty()) {
    const int d = f::add("Distance");
    f::setNumbers(d, "PointsList", edge_points);
    const double h_edge = rot.at("h_edge_m");
    const int t = f::add("Threshold");
    f::setNumber(t, "InField", d);
    f::setNumber(t, "SizeMin", h_edge);
    f::setNumber(t, "SizeMax", h_far);
    f::setNumber(t, "DistMin", 0.0);
    f::setNumber(t, "DistMax", std::max(h_far - h_edge, 0.0) / std::max(growth - 1.0, 1e-3));
    parts.push_back(t);
  }
  for (const auto& r : rot.value("regions", json::array())) {
    const double lo = r.at("z_lo_m"), hi = r.at("z_hi_m");
    const int cf = f::add("Cylinder");
    f::setNumber(cf, "Radius", r.at("radius_m"));
    f::setNumber(cf, "VIn", r.at("h_m"));
    f::setNumber(cf, "VOut", h_far);
    f::setNumber(cf, "XCenter", 0.0);
    f::setNumber(cf, "YCenter", 0.0);
    f::setNumber(cf, "ZCenter", 0.5 * (lo + hi));
    f::setNumber(cf, "XAxis", 0.0);
    f::setNumber(cf, "YAxis", 0.0);
    f::setNumber(cf, "ZAxis", 0.5 * (hi - lo));
    parts.push_back(cf);
  }
  const int bg = f::add("Min");
  f::setNumbers(bg, "FieldsList", parts);
  f::setAsBackgroundMesh(bg);
  gmsh::option::setNumber("Mesh.MeshSizeMax", h_far);
  gmsh::model::mesh::generate(3);
  // the bottom end (geo_cylinder's surface 4) on its own: the wake leaves through it, so the
  // hover solve gives it its own far-field kind (aero::HoverCfdOptions::outflow)
  const std::vector<int> outflow = {outer[4]};
  std::vector<int> rest = outer;
  rest.erase(rest.begin() + 4);
  DomainMesh dm = extract_current(
      "domain_" + name,
      {{"farfield", rest}, {"farfield_outflow", outflow}, {"wall_" + name, blade_surfaces}});
  improve_domain(job, dm);
  gmsh::model::remove();
  dm.seconds = seconds_since(t0);
  return dm;
}

/// Writes all domains into one model as discrete entities with physical groups, as .msh 4.1.
void write_grid(const std::vector<DomainMesh>& domains, const std::string& path, bool binary) {
  gmsh::model::add("grid");
  std::size_t node_offset = 0;
  int phys = 1;
  std::map<std::string, std::vector<int>> surface_groups;
  for (const auto& d : domains) {
    const int vol = gmsh::model::addDiscreteEntity(3);
    const std::size_t n = d.xyz.size() / 3;
    std::vector<std::size_t> tags(n);
    std::iota(tags.begin(), tags.end(), node_offset + 1);
    gmsh::model::mesh::addNodes(3, vol, tags, d.xyz);
    std::vector<std::size_t> tets(d.tets.size());
    for (std::size_t i = 0; i < tets.size(); ++i) tets[i] = d.tets[i] + node_offset + 1;
    gmsh::model::mesh::addElementsByType(vol, 4, {}, tets);
    const int g = gmsh::model::addPhysicalGroup(3, {vol}, phys++);
    gmsh::model::setPhysicalName(3, g, d.name);
    for (const auto& [name, tri] : d.tris) {
      if (tri.empty()) continue;
      const int s = gmsh::model::addDiscreteEntity(2);
      std::vector<std::size_t> t(tri.size());
      for (std::size_t i = 0; i < t.size(); ++i) t[i] = tri[i] + node_offset + 1;
      gmsh::model::mesh::addElementsByType(s, 2, {}, t);
      surface_groups[name].push_back(s);
    }
    node_offset += n;
  }
  for (const auto& [name, ents] : surface_groups) {
    const int g = gmsh::model::addPhysicalGroup(2, ents, phys++);
    gmsh::model::setPhysicalName(2, g, name);
  }
  gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
  gmsh::option::setNumber("Mesh.Binary", binary ? 1 : 0);
  gmsh::option::setNumber("Mesh.SaveAll", 0);
  gmsh::write(path);
}

/// One line per stage on stderr, always: Gmsh's HXT mesher calls exit(1) on cases it does not
/// handle ("Duplicated triangle ... FIX IT"), past every catch; the last line then names the
/// domain.
void announce(const std::string& stage) {
  std::cerr << "evtolsim-mesh: meshing " << stage << std::endl;
}

int run(const std::string& job_path) {
  const auto t_start = Clock::now();
  json job;
  {
    std::ifstream in(job_path);
    if (!in) {
      std::cerr << "evtolsim-mesh: error: cannot read job file " << job_path << "\n";
      return 2;
    }
    try {
      in >> job;
    } catch (const std::exception& e) {
      std::cerr << "evtolsim-mesh: error: " << job_path << ": " << e.what() << "\n";
      return 2;
    }
  }
  std::string stage = "initialising Gmsh";
  json report;
  try {
    gmsh::initialize();
    set_common_options(job);
    std::string version;
    gmsh::option::getString("General.Version", version);
    report["gmsh_version"] = version;
    std::vector<DomainMesh> domains;
    std::vector<DomainMesh> templates;
    const bool isolated = job.value("kind", std::string("vehicle")) == "isolated_rotor";
    if (isolated) {
      stage = "isolated rotor " + job.at("rotor").at("name").get<std::string>();
      announce(stage);
      domains.push_back(mesh_isolated_rotor(job));
      report["isolated_seconds"] = domains.back().seconds;
      report["isolated_optimisation"] = domains.back().improve;
    }
    const bool zones = job.value("rotor_zones", true);
    for (const auto& tpl : job.value("rotor_templates", json::array())) {
      if (!zones) break;  // the body domain alone: no rotor sub-domains
      stage = "rotor sub-domain of " + tpl.at("rotors_label").get<std::string>();
      announce(stage);
      templates.push_back(mesh_rotor_template(job, tpl));
      report["templates"].push_back({{"rotors", tpl.at("rotors_label")},
                                     {"tets", templates.back().tets.size() / 4},
                                     {"seconds", templates.back().seconds},
                                     {"optimisation", templates.back().improve}});
    }
    // Place each rotor's copy of its template grid: x_body = hub + R x_rotor.
    for (const auto& r : job.value("rotors", json::array())) {
      if (!zones) break;
      const auto& src = templates.at(r.at("template").get<int>());
      const std::string name = r.at("name");
      DomainMesh dm;
      dm.name = "domain_" + name;
      dm.tets = src.tets;
      const Eigen::Matrix3d rot = rot_of(r);
      const Eigen::Vector3d hub = vec3(r.at("hub_m"));
      dm.xyz.resize(src.xyz.size());
      for (std::size_t i = 0; i < src.xyz.size(); i += 3) {
        const Eigen::Vector3d p =
            hub + rot * Eigen::Vector3d(src.xyz[i], src.xyz[i + 1], src.xyz[i + 2]);
        dm.xyz[i] = p.x();
        dm.xyz[i + 1] = p.y();
        dm.xyz[i + 2] = p.z();
      }
      dm.tris["wall_" + name] = src.tris.at("blades");
      dm.tris["sliding_" + name + "_rotor"] = src.tris.at("interface");
      domains.push_back(std::move(dm));
    }
    if (!isolated) {
      stage = "body domain (outer box, body surfaces, rotor cylinders)";
      announce(stage);
      domains.insert(domains.begin(), mesh_body_domain(job));
      report["body_seconds"] = domains.front().seconds;
      report["body_optimisation"] = domains.front().improve;
    }
    report["domains"] = json::object();
    for (const auto& d : domains)
      report["domains"][d.name] = {{"tets", d.tets.size() / 4}, {"nodes", d.xyz.size() / 3}};
    stage = "writing " + job.at("out_msh").get<std::string>();
    write_grid(domains, job.at("out_msh"), job.value("binary", true));
    gmsh::finalize();
  } catch (const std::string& e) {  // Gmsh 4.8 throws std::string
    std::cerr << "evtolsim-mesh: error: " << stage << ": Gmsh: " << e << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "evtolsim-mesh: error: " << stage << ": " << e.what() << "\n";
    return 3;
  } catch (...) {
    std::cerr << "evtolsim-mesh: error: " << stage << ": Gmsh threw an unknown exception\n";
    return 3;
  }
  report["wall_time_s"] = seconds_since(t_start);
  const std::string rpath = job.at("out_report");
  const std::string tmp = rpath + ".tmp";
  {
    std::ofstream out(tmp);
    out << report.dump(2) << "\n";
    if (!out) {
      std::cerr << "evtolsim-mesh: error: cannot write " << rpath << "\n";
      return 3;
    }
  }
  std::rename(tmp.c_str(), rpath.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || std::string(argv[1]) == "--help") {
    std::cerr
        << "usage: evtolsim-mesh JOB.json   (written by `evtolsim mesh`; see docs/grids.md)\n";
    return argc == 2 ? 0 : 2;
  }
  return run(argv[1]);
}
