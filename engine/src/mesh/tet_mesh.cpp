#include "evtol/mesh/tet_mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <string>

#include <fmt/format.h>

#include "evtol/core/error.hpp"
#include "evtol/core/log.hpp"

namespace evtol::mesh {

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw ConfigError(SourceLocation{source, 0, 0}, "", what);
}

inline void sub3(const double* a, const double* b, double* r) {
  r[0] = a[0] - b[0];
  r[1] = a[1] - b[1];
  r[2] = a[2] - b[2];
}
inline void cross3(const double* a, const double* b, double* r) {
  r[0] = a[1] * b[2] - a[2] * b[1];
  r[1] = a[2] * b[0] - a[0] * b[2];
  r[2] = a[0] * b[1] - a[1] * b[0];
}
inline double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// Signed volume of tet (a,b,c,d): ((b-a) x (c-a)) . (d-a) / 6.
double signed_volume(const double* x, const std::int32_t* t) {
  double e1[3], e2[3], e3[3], c[3];
  sub3(x + 3 * t[1], x + 3 * t[0], e1);
  sub3(x + 3 * t[2], x + 3 * t[0], e2);
  sub3(x + 3 * t[3], x + 3 * t[0], e3);
  cross3(e1, e2, c);
  return dot3(c, e3) / 6.0;
}

double longest_edge(const double* x, const std::int32_t* t) {
  double h2 = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      double d[3];
      sub3(x + 3 * t[i], x + 3 * t[j], d);
      h2 = std::max(h2, dot3(d, d));
    }
  return std::sqrt(h2);
}

/// Spreads the low 21 bits of v so that there are two zero bits between each (Morton encoding).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

struct FaceKey {
  std::int32_t b, c;   // the two larger node indices (the smallest is the bucket)
  std::int32_t slot;   // 4*cell + local face, or tri index for tagged triangles
};

inline void sorted3(std::int32_t a, std::int32_t b, std::int32_t c, std::int32_t* out) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  out[0] = a;
  out[1] = b;
  out[2] = c;
}

}  // namespace

int TetMesh::boundary_index(const std::string& name) const {
  for (std::size_t i = 0; i < boundary_names.size(); ++i)
    if (boundary_names[i] == name) return static_cast<int>(i);
  return -1;
}

int TetMesh::zone_index(const std::string& name) const {
  for (std::size_t i = 0; i < zone_names.size(); ++i)
    if (zone_names[i] == name) return static_cast<int>(i);
  return -1;
}

double TetMesh::total_volume() const {
  double v = 0;
  for (double x : cell_volume) v += x;
  return v;
}

std::size_t TetMesh::memory_bytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return b(node_xyz) + b(cell_nodes) + b(cell_zone) + b(cell_volume) + b(cell_centroid) +
         b(cell_face) + b(cell_nbr) + b(cell_face_sign) + b(cell_input_index) + b(face_owner) +
         b(face_neighbour) + b(face_nodes) + b(face_area) + b(face_centroid) + b(boundary_face_tag) +
         b(boundary_tag_begin) + b(tagged_interior_face) + b(tagged_interior_tag);
}

TetMesh build_tet_mesh(RawTetMesh raw, const std::string& source, const BuildOptions& options) {
  TetMesh m;
  m.source = source;
  const std::int64_t n_nodes = static_cast<std::int64_t>(raw.node_xyz.size() / 3);
  const std::int64_t n_cells = static_cast<std::int64_t>(raw.tets.size() / 4);
  if (raw.node_xyz.size() % 3 != 0 || raw.tets.size() % 4 != 0 || raw.tris.size() % 3 != 0)
    fail(source, "internal: array sizes of the raw mesh are not multiples of 3/4/3");
  if (n_cells == 0) fail(source, "the mesh has no tetrahedra");
  if (raw.tet_zone.empty()) raw.tet_zone.assign(static_cast<std::size_t>(n_cells), 0);
  if (raw.zone_names.empty()) raw.zone_names.push_back("domain");
  if (raw.tri_tag.size() * 3 != raw.tris.size())
    fail(source, "internal: one boundary tag per triangle is required");
  const double* x = raw.node_xyz.data();

  // ---- node references, orientation, degenerate cells ----
  std::vector<char> used(static_cast<std::size_t>(n_nodes), 0);
  for (std::int64_t c = 0; c < n_cells; ++c) {
    std::int32_t* t = raw.tets.data() + 4 * c;
    for (int k = 0; k < 4; ++k) {
      if (t[k] < 0 || t[k] >= n_nodes)
        fail(source, fmt::format("cell {} references node {} but the mesh has {} nodes", c, t[k], n_nodes));
      used[static_cast<std::size_t>(t[k])] = 1;
    }
    const double v = signed_volume(x, t);
    const double h = longest_edge(x, t);
    if (!(std::abs(v) > options.min_volume_ratio * h * h * h))
      fail(source, fmt::format("cell {} is degenerate: volume {:.3e} with longest edge {:.3e} (nodes {} {} {} {})",
                               c, v, h, t[0], t[1], t[2], t[3]));
    if (v < 0) {
      if (!options.fix_orientation)
        fail(source, fmt::format("cell {} has negative volume {:.3e} (nodes {} {} {} {} at ({:.6g},{:.6g},{:.6g}))",
                                 c, v, t[0], t[1], t[2], t[3], x[3 * t[0]], x[3 * t[0] + 1], x[3 * t[0] + 2]));
      std::swap(t[2], t[3]);
    }
  }
  for (std::int64_t i = 0; i < n_nodes; ++i)
    if (!used[static_cast<std::size_t>(i)])
      fail(source, fmt::format("node {} at ({:.6g},{:.6g},{:.6g}) is not used by any tetrahedron", i,
                               x[3 * i], x[3 * i + 1], x[3 * i + 2]));
  for (std::size_t i = 0; i < raw.tris.size(); ++i)
    if (raw.tris[i] < 0 || raw.tris[i] >= n_nodes)
      fail(source, fmt::format("surface triangle {} references node {} but the mesh has {} nodes", i / 3,
                               raw.tris[i], n_nodes));

  // ---- cell order: Morton code of centroids ----
  std::vector<std::int32_t> order(static_cast<std::size_t>(n_cells));
  std::iota(order.begin(), order.end(), 0);
  if (options.reorder_cells) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (std::int64_t i = 0; i < n_nodes; ++i)
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], x[3 * i + d]);
        hi[d] = std::max(hi[d], x[3 * i + d]);
      }
    double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300});
    std::vector<std::uint64_t> code(static_cast<std::size_t>(n_cells));
    for (std::int64_t c = 0; c < n_cells; ++c) {
      const std::int32_t* t = raw.tets.data() + 4 * c;
      std::uint64_t q[3];
      for (int d = 0; d < 3; ++d) {
        const double cc = 0.25 * (x[3 * t[0] + d] + x[3 * t[1] + d] + x[3 * t[2] + d] + x[3 * t[3] + d]);
        q[d] = static_cast<std::uint64_t>((cc - lo[d]) / ext * 2097151.0);
      }
      code[static_cast<std::size_t>(c)] = spread_bits(q[0]) | spread_bits(q[1]) << 1 | spread_bits(q[2]) << 2;
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::int32_t a, std::int32_t b) { return code[static_cast<std::size_t>(a)] < code[static_cast<std::size_t>(b)]; });
  }
  m.node_xyz = std::move(raw.node_xyz);
  x = m.node_xyz.data();
  m.cell_nodes.resize(4 * static_cast<std::size_t>(n_cells));
  m.cell_zone.resize(static_cast<std::size_t>(n_cells));
  m.cell_input_index = order;
  for (std::int64_t c = 0; c < n_cells; ++c) {
    const auto src = static_cast<std::size_t>(order[static_cast<std::size_t>(c)]);
    for (int k = 0; k < 4; ++k) m.cell_nodes[4 * c + k] = raw.tets[4 * src + k];
    m.cell_zone[static_cast<std::size_t>(c)] = raw.tet_zone[src];
  }
  m.zone_names = std::move(raw.zone_names);
  raw.tets.clear();
  raw.tets.shrink_to_fit();

  // ---- cell geometry ----
  m.cell_volume.resize(static_cast<std::size_t>(n_cells));
  m.cell_centroid.resize(3 * static_cast<std::size_t>(n_cells));
  for (std::int64_t c = 0; c < n_cells; ++c) {
    const std::int32_t* t = m.cell_nodes.data() + 4 * c;
    m.cell_volume[static_cast<std::size_t>(c)] = signed_volume(x, t);
    for (int d = 0; d < 3; ++d)
      m.cell_centroid[3 * c + d] = 0.25 * (x[3 * t[0] + d] + x[3 * t[1] + d] + x[3 * t[2] + d] + x[3 * t[3] + d]);
  }

  // ---- faces: bucket the 4N face keys by their smallest node, sort each bucket ----
  // Local face k is opposite node k.
  static constexpr int kFaceNodes[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  std::vector<std::int64_t> start(static_cast<std::size_t>(n_nodes) + 1, 0);
  for (std::int64_t s = 0; s < 4 * n_cells; ++s) {
    const std::int32_t* t = m.cell_nodes.data() + 4 * (s / 4);
    const int k = static_cast<int>(s % 4);
    std::int32_t key[3];
    sorted3(t[kFaceNodes[k][0]], t[kFaceNodes[k][1]], t[kFaceNodes[k][2]], key);
    ++start[static_cast<std::size_t>(key[0]) + 1];
  }
  for (std::int64_t i = 0; i < n_nodes; ++i) start[i + 1] += start[i];
  std::vector<FaceKey> keys(static_cast<std::size_t>(4 * n_cells));
  {
    std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
    for (std::int64_t s = 0; s < 4 * n_cells; ++s) {
      const std::int32_t* t = m.cell_nodes.data() + 4 * (s / 4);
      const int k = static_cast<int>(s % 4);
      std::int32_t key[3];
      sorted3(t[kFaceNodes[k][0]], t[kFaceNodes[k][1]], t[kFaceNodes[k][2]], key);
      keys[static_cast<std::size_t>(fill[static_cast<std::size_t>(key[0])]++)] =
          FaceKey{key[1], key[2], static_cast<std::int32_t>(s)};
    }
  }
  auto key_less = [](const FaceKey& a, const FaceKey& b) {
    return a.b != b.b ? a.b < b.b : (a.c != b.c ? a.c < b.c : a.slot < b.slot);
  };
  // interior pairs (slotA < slotB) and boundary slots
  std::vector<std::array<std::int32_t, 2>> pairs;
  std::vector<std::int32_t> bslots;
  std::vector<std::int32_t> bslot_key_a;  // smallest node of each boundary slot, for tri matching
  pairs.reserve(static_cast<std::size_t>(2 * n_cells + 16));
  for (std::int64_t a = 0; a < n_nodes; ++a) {
    auto* first = keys.data() + start[a];
    auto* last = keys.data() + start[a + 1];
    std::sort(first, last, key_less);
    for (auto* p = first; p < last;) {
      auto* q = p + 1;
      while (q < last && q->b == p->b && q->c == p->c) ++q;
      const auto cnt = q - p;
      if (cnt == 1) {
        bslots.push_back(p->slot);
      } else if (cnt == 2) {
        pairs.push_back({p->slot, (p + 1)->slot});
      } else {
        fail(source, fmt::format("non-manifold face (nodes {} {} {}) is shared by {} cells (input cells {}, {}, {})",
                                 a, p->b, p->c, cnt, m.cell_input_index[static_cast<std::size_t>(p->slot / 4)],
                                 m.cell_input_index[static_cast<std::size_t>((p + 1)->slot / 4)],
                                 m.cell_input_index[static_cast<std::size_t>((p + 2)->slot / 4)]));
      }
      p = q;
    }
  }
  keys.clear();
  keys.shrink_to_fit();

  // ---- tagged triangles: match against faces ----
  std::vector<std::string> bnames = std::move(raw.boundary_names);
  const std::size_t n_tris = raw.tris.size() / 3;
  std::vector<std::array<std::int32_t, 4>> tri_keys(n_tris);  // sorted nodes + tri index
  for (std::size_t i = 0; i < n_tris; ++i) {
    std::int32_t k3[3];
    sorted3(raw.tris[3 * i], raw.tris[3 * i + 1], raw.tris[3 * i + 2], k3);
    tri_keys[i] = {k3[0], k3[1], k3[2], static_cast<std::int32_t>(i)};
  }
  std::sort(tri_keys.begin(), tri_keys.end());
  std::vector<char> tri_matched(n_tris, 0);
  auto slot_key = [&](std::int32_t s, std::int32_t* k3) {
    const std::int32_t* t = m.cell_nodes.data() + 4 * (s / 4);
    const int k = s % 4;
    sorted3(t[kFaceNodes[k][0]], t[kFaceNodes[k][1]], t[kFaceNodes[k][2]], k3);
  };
  auto find_tri = [&](const std::int32_t* k3) -> std::int32_t {
    const std::array<std::int32_t, 4> probe{k3[0], k3[1], k3[2], -1};
    auto it = std::lower_bound(tri_keys.begin(), tri_keys.end(), probe);
    if (it != tri_keys.end() && (*it)[0] == k3[0] && (*it)[1] == k3[1] && (*it)[2] == k3[2]) {
      // mark every duplicate of this triangle as matched; the first tag wins
      for (auto jt = it; jt != tri_keys.end() && (*jt)[0] == k3[0] && (*jt)[1] == k3[1] && (*jt)[2] == k3[2]; ++jt)
        tri_matched[static_cast<std::size_t>((*jt)[3])] = 1;
      return (*it)[3];
    }
    return -1;
  };

  // ---- interior faces ordered by (owner, neighbour), owner = lower cell index ----
  for (auto& p : pairs)
    if (p[0] / 4 > p[1] / 4) std::swap(p[0], p[1]);
  std::sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) {
    return a[0] / 4 != b[0] / 4 ? a[0] / 4 < b[0] / 4 : a[1] / 4 < b[1] / 4;
  });
  const std::int32_t n_int = static_cast<std::int32_t>(pairs.size());
  m.n_interior_faces = n_int;

  // boundary faces: tag each, then order by (tag, owner)
  std::vector<std::int32_t> btag(bslots.size());
  bool any_untagged = false;
  for (std::size_t i = 0; i < bslots.size(); ++i) {
    std::int32_t k3[3];
    slot_key(bslots[i], k3);
    const std::int32_t tri = find_tri(k3);
    if (tri >= 0) {
      btag[i] = raw.tri_tag[static_cast<std::size_t>(tri)];
    } else {
      btag[i] = -1;
      any_untagged = true;
    }
  }
  if (any_untagged) {
    int ut = -1;
    for (std::size_t i = 0; i < bnames.size(); ++i)
      if (bnames[i] == kUntaggedBoundary) ut = static_cast<int>(i);
    if (ut < 0) {
      ut = static_cast<int>(bnames.size());
      bnames.emplace_back(kUntaggedBoundary);
    }
    for (auto& t : btag)
      if (t < 0) t = ut;
  }
  std::vector<std::int32_t> border(bslots.size());
  std::iota(border.begin(), border.end(), 0);
  std::sort(border.begin(), border.end(), [&](std::int32_t a, std::int32_t b) {
    const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
    return btag[ua] != btag[ub] ? btag[ua] < btag[ub] : bslots[ua] < bslots[ub];
  });

  const std::int32_t n_faces = n_int + static_cast<std::int32_t>(bslots.size());
  m.face_owner.resize(static_cast<std::size_t>(n_faces));
  m.face_neighbour.assign(static_cast<std::size_t>(n_faces), -1);
  m.face_nodes.resize(3 * static_cast<std::size_t>(n_faces));
  m.cell_face.assign(4 * static_cast<std::size_t>(n_cells), -1);
  m.cell_nbr.assign(4 * static_cast<std::size_t>(n_cells), 0);
  m.cell_face_sign.assign(4 * static_cast<std::size_t>(n_cells), 0);
  auto set_face_nodes = [&](std::int32_t f, std::int32_t s) {
    const std::int32_t* t = m.cell_nodes.data() + 4 * (s / 4);
    const int k = s % 4;
    for (int j = 0; j < 3; ++j) m.face_nodes[3 * static_cast<std::size_t>(f) + j] = t[kFaceNodes[k][j]];
  };
  for (std::int32_t f = 0; f < n_int; ++f) {
    const auto& p = pairs[static_cast<std::size_t>(f)];
    const std::int32_t co = p[0] / 4, cn = p[1] / 4;
    m.face_owner[static_cast<std::size_t>(f)] = co;
    m.face_neighbour[static_cast<std::size_t>(f)] = cn;
    set_face_nodes(f, p[0]);
    m.cell_face[static_cast<std::size_t>(p[0])] = f;
    m.cell_nbr[static_cast<std::size_t>(p[0])] = cn;
    m.cell_face_sign[static_cast<std::size_t>(p[0])] = 1;
    m.cell_face[static_cast<std::size_t>(p[1])] = f;
    m.cell_nbr[static_cast<std::size_t>(p[1])] = co;
    m.cell_face_sign[static_cast<std::size_t>(p[1])] = -1;
    std::int32_t k3[3];
    slot_key(p[0], k3);
    const std::int32_t tri = find_tri(k3);
    if (tri >= 0) {
      m.tagged_interior_face.push_back(f);
      m.tagged_interior_tag.push_back(raw.tri_tag[static_cast<std::size_t>(tri)]);
    }
  }
  m.boundary_face_tag.resize(bslots.size());
  m.boundary_tag_begin.assign(bnames.size() + 1, 0);
  for (std::size_t i = 0; i < border.size(); ++i) {
    const auto src = static_cast<std::size_t>(border[i]);
    const std::int32_t s = bslots[src];
    const std::int32_t f = n_int + static_cast<std::int32_t>(i);
    m.face_owner[static_cast<std::size_t>(f)] = s / 4;
    set_face_nodes(f, s);
    m.cell_face[static_cast<std::size_t>(s)] = f;
    m.cell_nbr[static_cast<std::size_t>(s)] = -(static_cast<std::int32_t>(i) + 1);
    m.cell_face_sign[static_cast<std::size_t>(s)] = 1;
    m.boundary_face_tag[i] = btag[src];
    ++m.boundary_tag_begin[static_cast<std::size_t>(btag[src]) + 1];
  }
  for (std::size_t t = 0; t < bnames.size(); ++t) m.boundary_tag_begin[t + 1] += m.boundary_tag_begin[t];
  m.boundary_names = std::move(bnames);

  for (std::size_t i = 0; i < n_tris; ++i)
    if (!tri_matched[i])
      fail(source, fmt::format("surface triangle {} (nodes {} {} {}, group '{}') is not a face of any tetrahedron",
                               i, raw.tris[3 * i], raw.tris[3 * i + 1], raw.tris[3 * i + 2],
                               m.boundary_names[static_cast<std::size_t>(raw.tri_tag[i])]));

  // ---- face geometry: area vector oriented out of the owner ----
  m.face_area.resize(3 * static_cast<std::size_t>(n_faces));
  m.face_centroid.resize(3 * static_cast<std::size_t>(n_faces));
  for (std::int32_t f = 0; f < n_faces; ++f) {
    const std::int32_t* fn = m.face_nodes.data() + 3 * f;
    double e1[3], e2[3], s[3], fc[3], d[3];
    sub3(x + 3 * fn[1], x + 3 * fn[0], e1);
    sub3(x + 3 * fn[2], x + 3 * fn[0], e2);
    cross3(e1, e2, s);
    for (int k = 0; k < 3; ++k) {
      s[k] *= 0.5;  // triangle area vector = (b-a)x(c-a)/2
      fc[k] = (x[3 * fn[0] + k] + x[3 * fn[1] + k] + x[3 * fn[2] + k]) / 3.0;
    }
    sub3(fc, m.cell_centroid.data() + 3 * m.face_owner[static_cast<std::size_t>(f)], d);
    const double sgn = dot3(s, d) < 0 ? -1.0 : 1.0;
    for (int k = 0; k < 3; ++k) {
      m.face_area[3 * static_cast<std::size_t>(f) + k] = sgn * s[k];
      m.face_centroid[3 * static_cast<std::size_t>(f) + k] = fc[k];
    }
  }

  // ---- closed cells: sum of outward area vectors is zero (divergence theorem) ----
  for (std::int64_t c = 0; c < n_cells; ++c) {
    double sum[3] = {0, 0, 0}, amax = 0;
    for (int k = 0; k < 4; ++k) {
      const std::int32_t f = m.cell_face[4 * c + k];
      const double sg = m.cell_face_sign[4 * c + k];
      const double* a = m.face_area.data() + 3 * f;
      for (int d = 0; d < 3; ++d) sum[d] += sg * a[d];
      amax = std::max(amax, std::sqrt(dot3(a, a)));
    }
    if (std::sqrt(dot3(sum, sum)) > 1e-10 * amax)
      fail(source, fmt::format("cell {} (input cell {}) at ({:.6g},{:.6g},{:.6g}) is not closed: |sum S n| = {:.3e} "
                               "with face areas up to {:.3e}",
                               c, m.cell_input_index[static_cast<std::size_t>(c)], m.cell_centroid[3 * c],
                               m.cell_centroid[3 * c + 1], m.cell_centroid[3 * c + 2], std::sqrt(dot3(sum, sum)), amax));
  }
  log::get("mesh")->debug("{}: {} nodes, {} cells, {} interior + {} boundary faces, {} boundary tags", source,
                          n_nodes, n_cells, n_int, m.n_boundary_faces(), m.boundary_names.size());
  return m;
}

namespace {
/// Sign of the volume of the Kuhn tet (0, e_a, e_a+e_b, e_a+e_b+e_c): the sign of the permutation.
int kuhn_sign(const int* pm) {
  int inv = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      if (pm[i] > pm[j]) ++inv;
  return inv % 2 == 0 ? 1 : -1;
}
}  // namespace

RawTetMesh make_box_tets(const BoxSpec& spec) {
  RawTetMesh r;
  const int nx = spec.n[0], ny = spec.n[1], nz = spec.n[2];
  if (nx < 1 || ny < 1 || nz < 1) throw ConfigError(SourceLocation{}, "mesh.n", "box needs n >= 1 on each axis");
  auto nid = [&](int i, int j, int k) { return static_cast<std::int32_t>((k * (ny + 1) + j) * (nx + 1) + i); };
  r.node_xyz.resize(3 * static_cast<std::size_t>((nx + 1) * (ny + 1) * (nz + 1)));
  const double h[3] = {(spec.hi[0] - spec.lo[0]) / nx, (spec.hi[1] - spec.lo[1]) / ny, (spec.hi[2] - spec.lo[2]) / nz};
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const int idx[3] = {i, j, k};
        const int nmax[3] = {nx, ny, nz};
        double* p = r.node_xyz.data() + 3 * nid(i, j, k);
        for (int d = 0; d < 3; ++d) {
          p[d] = spec.lo[d] + idx[d] * h[d];
          const bool on_face = idx[d] == 0 || idx[d] == nmax[d];
          const double rnd = uni(rng);
          if (spec.perturb > 0 && !on_face) p[d] += spec.perturb * h[d] * rnd;
        }
      }
  // Kuhn split: 6 tets around the diagonal v000-v111, one per permutation of the axes.
  static constexpr int kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  r.tets.reserve(24 * static_cast<std::size_t>(nx * ny * nz));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& pm : kPerm) {
          int c[3] = {i, j, k};
          std::int32_t t[4];
          t[0] = nid(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[pm[s]];
            t[s + 1] = nid(c[0], c[1], c[2]);
          }
          if (kuhn_sign(pm) < 0) std::swap(t[2], t[3]);  // orientation of the unperturbed lattice
          r.tets.insert(r.tets.end(), t, t + 4);
        }
  r.tet_zone.assign(r.tets.size() / 4, 0);
  r.zone_names = {"domain"};
  r.boundary_names = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  // boundary triangles: split each boundary quad the way the Kuhn split does (through the
  // corner with the smallest index sum and the largest), found by matching on build.
  auto quad = [&](std::int32_t a, std::int32_t b, std::int32_t c, std::int32_t d, std::int32_t tag) {
    // a-b-c-d around the quad, a = low corner, c = high corner: the Kuhn diagonal is a-c
    r.tris.insert(r.tris.end(), {a, b, c, a, c, d});
    r.tri_tag.insert(r.tri_tag.end(), {tag, tag});
  };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      quad(nid(0, j, k), nid(0, j + 1, k), nid(0, j + 1, k + 1), nid(0, j, k + 1), 0);
      quad(nid(nx, j, k), nid(nx, j + 1, k), nid(nx, j + 1, k + 1), nid(nx, j, k + 1), 1);
    }
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i) {
      quad(nid(i, 0, k), nid(i + 1, 0, k), nid(i + 1, 0, k + 1), nid(i, 0, k + 1), 2);
      quad(nid(i, ny, k), nid(i + 1, ny, k), nid(i + 1, ny, k + 1), nid(i, ny, k + 1), 3);
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      quad(nid(i, j, 0), nid(i + 1, j, 0), nid(i + 1, j + 1, 0), nid(i, j + 1, 0), 4);
      quad(nid(i, j, nz), nid(i + 1, j, nz), nid(i + 1, j + 1, nz), nid(i, j + 1, nz), 5);
    }
  return r;
}

}  // namespace evtol::mesh
