// prepare_vehicle(): loads and places every surface, sizes the rotor sub-domains and refuses bad
// input before any meshing starts (the mesher itself only sees checked, closed surfaces).
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

#include "evtol/core/log.hpp"
#include "evtol/geometry/mesh_tools.hpp"
#include "evtol/mesh/mesher.hpp"

namespace evtol::mesh {

namespace {

using Vec3 = Eigen::Vector3d;

std::string pt(const Vec3& p) { return fmt::format("({:.4g}, {:.4g}, {:.4g}) m", p.x(), p.y(), p.z()); }

/// Segment [p, q] against triangle (a, b, c), Moller & Trumbore (1997), excluding the endpoints.
bool segment_hits_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c,
                           Vec3* hit) {
  const Vec3 d = q - p, e1 = b - a, e2 = c - a;
  const Vec3 h = d.cross(e2);
  const double det = e1.dot(h);
  const double scale = e1.norm() * e2.norm() * d.norm();
  if (std::abs(det) <= 1e-12 * scale) return false;  // parallel or coplanar: not counted
  const double inv = 1.0 / det;
  const Vec3 s = p - a;
  const double u = inv * s.dot(h);
  if (u < 1e-9 || u > 1.0 - 1e-9) return false;
  const Vec3 qv = s.cross(e1);
  const double v = inv * d.dot(qv);
  if (v < 1e-9 || u + v > 1.0 - 1e-9) return false;
  const double t = inv * e2.dot(qv);
  if (t <= 1e-9 || t >= 1.0 - 1e-9) return false;
  if (hit) *hit = p + t * d;
  return true;
}

/// Two triangles that share no vertex intersect iff an edge of one crosses the other
/// (non-coplanar case; coplanar overlaps are not detected).
bool triangles_intersect(const Vec3 (&t1)[3], const Vec3 (&t2)[3], Vec3* hit) {
  for (int k = 0; k < 3; ++k) {
    if (segment_hits_triangle(t1[k], t1[(k + 1) % 3], t2[0], t2[1], t2[2], hit)) return true;
    if (segment_hits_triangle(t2[k], t2[(k + 1) % 3], t1[0], t1[1], t1[2], hit)) return true;
  }
  return false;
}

}  // namespace

/// First self-intersection of a surface (triangle pairs sharing no vertex), found with a uniform
/// grid over the triangles' bounding boxes. Returns false if there is none.
bool find_self_intersection(const geometry::SurfaceMesh& m, Vec3* where, int* tri_a, int* tri_b) {
  const auto& V = m.vertices_m;
  const auto& T = m.triangles;
  if (T.size() < 2) return false;
  Eigen::AlignedBox3d box = m.bounds();
  const double diag = std::max(box.diagonal().norm(), 1e-12);
  // About one triangle per cell on average.
  const double cell = std::max(diag / std::cbrt(static_cast<double>(T.size())) * 0.5, 1e-9 * diag);
  auto key = [&](int i, int j, int k) {
    return (static_cast<long long>(i) * 73856093LL) ^ (static_cast<long long>(j) * 19349663LL) ^
           (static_cast<long long>(k) * 83492791LL);
  };
  std::unordered_map<long long, std::vector<int>> grid;
  std::vector<std::array<int, 6>> range(T.size());
  for (std::size_t t = 0; t < T.size(); ++t) {
    Eigen::AlignedBox3d b;
    for (int k = 0; k < 3; ++k) b.extend(V[T[t][k]]);
    auto& r = range[t];
    for (int d = 0; d < 3; ++d) {
      r[d] = static_cast<int>(std::floor((b.min()[d] - box.min()[d]) / cell));
      r[d + 3] = static_cast<int>(std::floor((b.max()[d] - box.min()[d]) / cell));
    }
    for (int i = r[0]; i <= r[3]; ++i)
      for (int j = r[1]; j <= r[4]; ++j)
        for (int k = r[2]; k <= r[5]; ++k) grid[key(i, j, k)].push_back(static_cast<int>(t));
  }
  for (const auto& [k, list] : grid) {
    for (std::size_t x = 0; x < list.size(); ++x) {
      for (std::size_t y = x + 1; y < list.size(); ++y) {
        const auto& a = T[list[x]];
        const auto& b = T[list[y]];
        bool shared = false;
        for (int p = 0; p < 3; ++p)
          for (int q = 0; q < 3; ++q) shared |= a[p] == b[q];
        if (shared) continue;
        const Vec3 ta[3] = {V[a[0]], V[a[1]], V[a[2]]};
        const Vec3 tb[3] = {V[b[0]], V[b[1]], V[b[2]]};
        if (triangles_intersect(ta, tb, where)) {
          if (tri_a) *tri_a = list[x];
          if (tri_b) *tri_b = list[y];
          return true;
        }
      }
    }
  }
  return false;
}

namespace {

void check_closed_surface(const geometry::SurfaceMesh& m, const config::MeshRef& ref,
                          const std::string& what, DiagnosticList& diags) {
  const auto chk = geometry::check_surface(m);
  if (!chk.closed_and_oriented()) {
    diags.add(ref.where, what,
              fmt::format("surface '{}' of {} is not watertight: {} open, {} non-manifold, {} "
                          "inconsistently oriented edges; first problem at {} (the mesher needs "
                          "closed, outward-oriented surfaces)",
                          m.name, ref.file.string(), chk.open_edges, chk.non_manifold_edges,
                          chk.inconsistent_edges, pt(chk.first_problem_m)));
    return;
  }
  Vec3 where;
  int ta = -1, tb = -1;
  if (find_self_intersection(m, &where, &ta, &tb)) {
    diags.add(ref.where, what,
              fmt::format("surface '{}' of {} intersects itself near {} (triangles {} and {})",
                          m.name, ref.file.string(), pt(where), ta, tb));
  }
}

/// Points filling a cylinder (axis, centre, r, hh) for the overlap tests.
std::vector<Vec3> cylinder_samples(const RotorDomain& c, bool surface_only) {
  std::vector<Vec3> pts;
  const int nr = surface_only ? 1 : 6, nt = 48, nz = 9;
  for (int ir = 0; ir <= nr; ++ir) {
    const double r = c.radius_m * (surface_only ? 1.0 : static_cast<double>(ir) / nr);
    for (int it = 0; it < (r == 0.0 ? 1 : nt); ++it) {
      const double th = 2.0 * M_PI * it / nt;
      for (int iz = 0; iz < nz; ++iz) {
        const double z = c.half_height_m * (-1.0 + 2.0 * iz / (nz - 1));
        pts.push_back(c.hub_m + c.rot_body_from_rotor * Vec3(r * std::cos(th), r * std::sin(th), z));
      }
    }
  }
  if (surface_only) {  // the two disks
    for (int ir = 0; ir < 6; ++ir)
      for (int it = 0; it < nt; ++it)
        for (double z : {-c.half_height_m, c.half_height_m}) {
          const double r = c.radius_m * ir / 6.0, th = 2.0 * M_PI * it / nt;
          pts.push_back(c.hub_m + c.rot_body_from_rotor * Vec3(r * std::cos(th), r * std::sin(th), z));
        }
  }
  return pts;
}

/// Signed "inside" margin of p for cylinder c (> 0 inside).
double inside_margin(const RotorDomain& c, const Vec3& p) {
  const Vec3 l = c.rot_body_from_rotor.transpose() * (p - c.hub_m);
  return std::min(c.radius_m - std::hypot(l.x(), l.y()), c.half_height_m - std::abs(l.z()));
}

/// Lower bound of the gap between two cylinders (< 0: they overlap), exact enough for parallel
/// axes; for other axes, sampling of each volume against the other.
double cylinder_gap(const RotorDomain& a, const RotorDomain& b, Vec3* where) {
  const Vec3 ax = a.axis();
  if (std::abs(ax.dot(b.axis())) > 1.0 - 1e-9) {
    const Vec3 d = b.hub_m - a.hub_m;
    const double along = d.dot(ax);
    const double radial = (d - along * ax).norm();
    const double radial_gap = radial - a.radius_m - b.radius_m;
    const double axial_gap = std::abs(along) - a.half_height_m - b.half_height_m;
    *where = a.hub_m + 0.5 * d;
    return std::max(radial_gap, axial_gap);
  }
  *where = 0.5 * (a.hub_m + b.hub_m);
  for (const auto& [p, q] : {std::pair{&a, &b}, std::pair{&b, &a}})
    for (const Vec3& s : cylinder_samples(*p, false))
      if (inside_margin(*q, s) > 0.0) {
        *where = s;
        return -1.0;
      }
  return std::numeric_limits<double>::infinity();  // no sample of either inside the other
}

/// Recursively splits a triangle until its edges are below h and tests the points.
bool triangle_enters(const RotorDomain& c, const Vec3& a, const Vec3& b, const Vec3& d, double h,
                     Vec3* where, int depth = 0) {
  for (const Vec3& p : {a, b, d, Vec3((a + b + d) / 3.0)})
    if (inside_margin(c, p) > 0.0) {
      *where = p;
      return true;
    }
  const double e = std::max({(a - b).norm(), (b - d).norm(), (d - a).norm()});
  if (e < h || depth > 12) return false;
  const Vec3 ab = 0.5 * (a + b), bd = 0.5 * (b + d), da = 0.5 * (d + a);
  return triangle_enters(c, a, ab, da, h, where, depth + 1) ||
         triangle_enters(c, ab, b, bd, h, where, depth + 1) ||
         triangle_enters(c, da, bd, d, h, where, depth + 1) ||
         triangle_enters(c, ab, bd, da, h, where, depth + 1);
}

std::string template_key(const config::RotorConfig& r, double R, double hh) {
  std::string k = fmt::format("R={:.12g} hh={:.12g}", R, hh);
  for (const auto& m : r.blade_meshes)
    k += fmt::format("|{} s={:.12g} o={:.12g},{:.12g},{:.12g} r={:.12g},{:.12g},{:.12g}", m.file.string(),
                     m.scale, m.offset_m.x(), m.offset_m.y(), m.offset_m.z(), m.rotation_rpy_rad.x(),
                     m.rotation_rpy_rad.y(), m.rotation_rpy_rad.z());
  return k;
}

}  // namespace

PreparedVehicle prepare_vehicle(const config::VehicleConfig& vehicle, const MeshingParams& params) {
  auto log = log::get("mesh");
  PreparedVehicle pv;
  pv.name = vehicle.name;
  DiagnosticList diags;
  const SourceLocation vfile{vehicle.file.string(), 0, 0};

  // ---- body ----
  for (std::size_t i = 0; i < vehicle.body_meshes.size(); ++i) {
    const auto& ref = vehicle.body_meshes[i];
    const std::string key = fmt::format("body_meshes[{}]", i);
    if (!ref.closed) {
      diags.add(ref.where, key, fmt::format("{} is marked closed: false, but the mesher needs a closed "
                                            "body surface (a wall between the body and the air)",
                                            ref.file.string()));
      continue;
    }
    for (auto& part : geometry::load_surface(ref)) {
      check_closed_surface(part, ref, key, diags);
      pv.body_volume_m3 += part.enclosed_volume_m3();
      pv.body_part_files.push_back(ref.file.string());
      pv.body_parts.push_back(std::move(part));
    }
  }
  for (std::size_t i = 0; i < pv.body_parts.size(); ++i)
    for (std::size_t j = i + 1; j < pv.body_parts.size(); ++j)
      if (geometry::surfaces_intersect_or_nest(pv.body_parts[i], pv.body_parts[j], 0.0))
        diags.add(vfile, "body_meshes",
                  fmt::format("body parts '{}' ({}) and '{}' ({}) cross or are nested; give the "
                              "mesher one closed surface per separate body part",
                              pv.body_parts[i].name, pv.body_part_files[i], pv.body_parts[j].name,
                              pv.body_part_files[j]));

  // ---- rotors: blades in the rotor frame, cylinder sizes ----
  std::map<std::string, int> templates;
  for (std::size_t i = 0; i < vehicle.rotors.size(); ++i) {
    const auto& rc = vehicle.rotors[i];
    const std::string key = fmt::format("rotors[{}]", i);
    RotorDomain rd;
    rd.name = rc.name;
    rd.hub_m = rc.position_m;
    rd.rot_body_from_rotor = rotor_frame(rc.axis);
    rd.diameter_m = rc.diameter_m;
    rd.coaxial_partner = rc.coaxial_partner;
    if (rc.blade_meshes.empty())
      diags.add(rc.where, key + ".blade_meshes",
                fmt::format("rotor '{}' has no blade surfaces; the rotor sub-domain needs its blades "
                            "as walls (set rotor_defaults.blade_meshes or rotors[{}].blade_meshes)",
                            rc.name, i));
    double z_extent = 0.0;
    for (std::size_t b = 0; b < rc.blade_meshes.size(); ++b) {
      const auto& ref = rc.blade_meshes[b];
      const std::string bkey = fmt::format("{}.blade_meshes[{}]", key, b);
      if (!ref.closed) {
        diags.add(ref.where, bkey,
                  fmt::format("rotor '{}': blade mesh {} is marked closed: false, but the mesher "
                              "needs closed blade surfaces", rc.name, ref.file.string()));
        continue;
      }
      for (auto& part : geometry::load_surface(ref)) {
        check_closed_surface(part, ref, bkey, diags);
        for (const auto& v : part.vertices_m) z_extent = std::max(z_extent, std::abs(v.z()));
        pv.blade_volume_m3 += part.enclosed_volume_m3();
        rd.blade_files.push_back(ref.file.string());
        rd.blades_rotor_frame.push_back(std::move(part));
      }
    }
    rd.radius_m = 0.5 * rc.diameter_m + params.radial_clearance_m;
    rd.half_height_m = params.rotor_half_height_m > 0.0 ? params.rotor_half_height_m
                                                        : z_extent + params.axial_clearance_m;
    // A blade must stay inside its sub-domain (with one interface cell of room).
    for (std::size_t b = 0; b < rd.blades_rotor_frame.size(); ++b) {
      const auto& part = rd.blades_rotor_frame[b];
      double worst = 1e300;
      Vec3 worst_p = Vec3::Zero();
      for (const auto& v : part.vertices_m) {
        const double m = std::min(rd.radius_m - std::hypot(v.x(), v.y()), rd.half_height_m - std::abs(v.z()));
        if (m < worst) {
          worst = m;
          worst_p = v;
        }
      }
      if (worst <= 0.0) {
        const Vec3 pb = rd.hub_m + rd.rot_body_from_rotor * worst_p;
        diags.add(rc.where, key,
                  fmt::format("rotor '{}': blade surface '{}' ({}) crosses the rotor sub-domain "
                              "boundary at {} in the body frame (r = {:.4g} m, z = {:.4g} m in the "
                              "rotor frame; the cylinder has radius {:.4g} m = diameter_m/2 + "
                              "meshing.radial_clearance_m and half-height {:.4g} m)",
                              rc.name, part.name, rd.blade_files[b], pt(pb),
                              std::hypot(worst_p.x(), worst_p.y()), worst_p.z(), rd.radius_m,
                              rd.half_height_m));
      }
    }
    auto [it, fresh] = templates.emplace(template_key(rc, rd.radius_m, rd.half_height_m),
                                         static_cast<int>(templates.size()));
    rd.template_index = it->second;
    pv.rotors.push_back(std::move(rd));
  }
  if (!diags.empty()) diags.throw_if_any();

  // ---- rotor sub-domains must not overlap; coaxial pairs keep body cells between them ----
  for (std::size_t i = 0; i < pv.rotors.size(); ++i) {
    for (std::size_t j = i + 1; j < pv.rotors.size(); ++j) {
      const auto& a = pv.rotors[i];
      const auto& b = pv.rotors[j];
      Vec3 where;
      const double gap = cylinder_gap(a, b, &where);
      const bool coaxial = a.coaxial_partner == static_cast<int>(j);
      const double need = coaxial ? 0.5 * params.h_interface_m : 0.0;
      if (gap <= need) {
        diags.add(vehicle.rotors[j].where, fmt::format("rotors[{}]", j),
                  coaxial ? fmt::format("coaxial rotors '{}' and '{}': their sub-domains leave a "
                                        "gap of {:.4g} m near {}, but the grid keeps body cells "
                                        "between coaxial partners (at least h_interface/2 = {:.4g} m); "
                                        "lower meshing.axial_clearance_m or move the rotors apart",
                                        a.name, b.name, gap, pt(where), need)
                          : fmt::format("the rotor sub-domains of '{}' and '{}' overlap near {} "
                                        "(cylinders of radius {:.4g} m and {:.4g} m); move the "
                                        "rotors apart or lower meshing.radial_clearance_m",
                                        a.name, b.name, pt(where), a.radius_m, b.radius_m));
      }
    }
  }
  // ---- the body must not enter any rotor sub-domain ----
  for (std::size_t i = 0; i < pv.rotors.size(); ++i) {
    const auto& c = pv.rotors[i];
    const double h = std::min(c.radius_m, c.half_height_m) * 0.5;
    for (std::size_t p = 0; p < pv.body_parts.size(); ++p) {
      const auto& body = pv.body_parts[p];
      Vec3 where;
      bool hit = false;
      for (const auto& t : body.triangles) {
        if (triangle_enters(c, body.vertices_m[t[0]], body.vertices_m[t[1]], body.vertices_m[t[2]], h, &where)) {
          hit = true;
          break;
        }
      }
      if (!hit) {  // the cylinder may sit inside the body, or the body may pass through a face
        for (const Vec3& s : cylinder_samples(c, true)) {
          if (std::abs(geometry::winding_number(body, s)) > 0.5) {
            where = s;
            hit = true;
            break;
          }
        }
      }
      if (hit)
        diags.add(vehicle.rotors[i].where, fmt::format("rotors[{}]", i),
                  fmt::format("body surface '{}' ({}) pierces the sub-domain of rotor '{}' near {} "
                              "(cylinder radius {:.4g} m, half-height {:.4g} m about the hub {}); "
                              "move the rotor or lower meshing.radial_clearance_m / axial_clearance_m",
                              body.name, pv.body_part_files[p], c.name, pt(where), c.radius_m,
                              c.half_height_m, pt(c.hub_m)));
    }
  }
  diags.throw_if_any();

  // ---- outer box ----
  Eigen::AlignedBox3d bounds;
  for (const auto& b : pv.body_parts) bounds.extend(b.bounds());
  for (const auto& c : pv.rotors)
    for (const Vec3& s : cylinder_samples(c, true)) bounds.extend(s);
  if (bounds.isEmpty()) throw ConfigError(vfile, "", "the vehicle has neither body surfaces nor rotors to mesh");
  const Vec3 ext = bounds.sizes();
  pv.span_m = ext.maxCoeff();
  const double margin = params.farfield_margin_spans * pv.span_m;
  pv.box_lo_m = bounds.min() - Vec3::Constant(margin);
  pv.box_hi_m = bounds.max() + Vec3::Constant(margin);
  log->info("{}: {} body part(s), {} rotor(s) in {} template(s), span {:.3g} m, far-field box {} to {}",
            pv.name, pv.body_parts.size(), pv.rotors.size(), templates.size(), pv.span_m,
            pt(pv.box_lo_m), pt(pv.box_hi_m));
  return pv;
}

}  // namespace evtol::mesh
