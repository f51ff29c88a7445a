#pragma once
// Tetrahedral grid with a face-based connectivity for cell-centred finite volumes.
// Flat arrays only (no per-cell objects, no virtual calls): the flux loops index them directly,
// and a GPU back end can copy them as they are. Lengths are in metres (or the case's reference
// length when the case is non-dimensional); area vectors point from owner to neighbour (or out of
// the domain on boundary faces).
#include <cstdint>
#include <string>
#include <vector>

namespace evtol::mesh {

/// What a reader or generator hands to build_tet_mesh(): raw elements with 0-based node indices.
struct RawTetMesh {
  std::vector<double> node_xyz;        ///< 3 per node
  std::vector<std::int32_t> tets;      ///< 4 node indices per tet
  std::vector<std::int32_t> tet_zone;  ///< zone index per tet (into zone_names)
  std::vector<std::string> zone_names; ///< e.g. "domain_body", "domain_rotor_3"
  std::vector<std::int32_t> tris;      ///< 3 node indices per tagged surface triangle
  std::vector<std::int32_t> tri_tag;   ///< boundary tag per triangle (into boundary_names)
  std::vector<std::string> boundary_names;  ///< e.g. "farfield", "wall_body", "sliding_rotor_3_inner"
};

struct BuildOptions {
  /// Reorder cells along a Morton (Z-order) curve of their centroids for cache locality.
  bool reorder_cells = true;
  /// Flip negatively oriented tets instead of refusing them (some meshers write them).
  bool fix_orientation = false;
  /// A tet is degenerate if V < min_volume_ratio * h^3 with h the longest edge.
  double min_volume_ratio = 1e-12;
};

/// Name used for boundary faces that no surface triangle of the input tags.
inline constexpr const char* kUntaggedBoundary = "untagged";

struct TetMesh {
  std::string source;  ///< file name or generator description, used in error messages

  // ---- nodes and cells ----
  std::vector<double> node_xyz;         ///< 3 per node
  std::vector<std::int32_t> cell_nodes; ///< 4 per cell, positively oriented
  std::vector<std::int32_t> cell_zone;  ///< zone id per cell
  std::vector<std::string> zone_names;
  std::vector<double> cell_volume;      ///< m^3
  std::vector<double> cell_centroid;    ///< 3 per cell
  /// Per cell and local face k (opposite node k): the global face index.
  std::vector<std::int32_t> cell_face;
  /// Per cell and local face: the cell across that face (>= 0), or -(b+1) for boundary face b
  /// (b counted from n_interior_faces, i.e. face index = n_interior_faces + b).
  std::vector<std::int32_t> cell_nbr;
  /// Per cell and local face: +1 if the cell owns the face (area vector points out of it), -1 if not.
  std::vector<std::int8_t> cell_face_sign;
  /// Input cell index of each cell (the inverse of the reordering), for error messages.
  std::vector<std::int32_t> cell_input_index;

  // ---- faces: interior faces [0, n_interior_faces), then boundary faces grouped by tag ----
  std::int32_t n_interior_faces = 0;
  std::vector<std::int32_t> face_owner;
  std::vector<std::int32_t> face_neighbour;  ///< -1 on boundary faces
  std::vector<std::int32_t> face_nodes;      ///< 3 per face
  std::vector<double> face_area;             ///< 3 per face: area vector S n (m^2)
  std::vector<double> face_centroid;         ///< 3 per face
  /// Per boundary face (index f - n_interior_faces): tag into boundary_names.
  std::vector<std::int32_t> boundary_face_tag;
  std::vector<std::string> boundary_names;
  /// Boundary faces of tag t are [boundary_tag_begin[t], boundary_tag_begin[t+1]) (boundary-local).
  std::vector<std::int32_t> boundary_tag_begin;
  /// Tagged triangles that lie inside the domain (e.g. a conformal sliding interface):
  /// interior face index and tag. Kept for the sliding-mesh code; the flux loop ignores them.
  std::vector<std::int32_t> tagged_interior_face;
  std::vector<std::int32_t> tagged_interior_tag;

  [[nodiscard]] std::int32_t n_nodes() const { return static_cast<std::int32_t>(node_xyz.size() / 3); }
  [[nodiscard]] std::int32_t n_cells() const { return static_cast<std::int32_t>(cell_nodes.size() / 4); }
  [[nodiscard]] std::int32_t n_faces() const { return static_cast<std::int32_t>(face_owner.size()); }
  [[nodiscard]] std::int32_t n_boundary_faces() const { return n_faces() - n_interior_faces; }
  /// Index of a boundary name, or -1.
  [[nodiscard]] int boundary_index(const std::string& name) const;
  /// Index of a zone name, or -1.
  [[nodiscard]] int zone_index(const std::string& name) const;
  /// Sum of cell volumes.
  [[nodiscard]] double total_volume() const;
  /// Approximate bytes held by the arrays.
  [[nodiscard]] std::size_t memory_bytes() const;
};

/// Builds connectivity and geometry and checks the grid. Throws ConfigError naming raw's source,
/// and the offending cell / node / face, for: negative or degenerate volume, unreferenced nodes,
/// non-manifold faces (shared by more than two cells), tagged triangles that are no face of any
/// tet, and cells whose face area vectors do not sum to zero.
TetMesh build_tet_mesh(RawTetMesh raw, const std::string& source, const BuildOptions& options = {});

/// Structured box [lo, hi] of nx*ny*nz hexahedra, each split into 6 tets (Kuhn split, conforming).
/// Boundary tags "xmin","xmax","ymin","ymax","zmin","zmax"; one zone "domain".
/// perturb > 0 moves interior nodes randomly by up to perturb*h in each direction (seeded),
/// and nodes on a box face within that face's plane.
struct BoxSpec {
  double lo[3] = {0, 0, 0};
  double hi[3] = {1, 1, 1};
  int n[3] = {4, 4, 4};
  double perturb = 0.0;
  unsigned seed = 1;
};
RawTetMesh make_box_tets(const BoxSpec& spec);

}  // namespace evtol::mesh
