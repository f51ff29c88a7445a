#pragma once
// Gmsh .msh reader: format 4.1 (ASCII and binary) and 2.2 (ASCII).
// Volume physical groups become zones (per-cell zone id), surface physical groups become
// boundary tags; names come from $PhysicalNames (a group without a name is called "group_<tag>").
// Linear tetrahedra (type 4) and triangles (type 2) are read; points and lines are skipped;
// any other 3-D element (higher order, hexahedra, prisms) is refused.
#include <filesystem>
#include <string>

#include "evtol/mesh/tet_mesh.hpp"

namespace evtol::mesh {

/// Parses the file into raw arrays. Throws ConfigError with file:line and what is wrong.
RawTetMesh read_msh_raw(const std::filesystem::path& path);

/// read_msh_raw + build_tet_mesh.
TetMesh read_msh(const std::filesystem::path& path, const BuildOptions& options = {});

/// Writes a .msh 2.2 ASCII file (tets with zone physical tags, tagged boundary triangles), e.g.
/// for gmshToFoam or for tests.
void write_msh22(const std::filesystem::path& path, const TetMesh& mesh);

}  // namespace evtol::mesh
