// Surface loading against hostile input (regressions of fuzzing findings): welding points whose
// cell index lies beyond long long, a surface whose triangles all collapse, non-finite vertices.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "evtol/core/error.hpp"
#include "evtol/geometry/mesh_tools.hpp"
#include "evtol/geometry/surface_mesh.hpp"

namespace {
namespace fs = std::filesystem;
using evtol::geometry::SurfaceMesh;

SurfaceMesh triangle_at(const Eigen::Vector3d& p) {
  SurfaceMesh m;
  m.vertices_m = {p, p, p};
  m.triangles = {{0, 1, 2}};
  return m;
}

TEST(SurfaceHostile, WeldingCoincidentPointsWithAZeroToleranceMergesThem) {
  // tolerance 0 -> 1e-300: the cell index 1/1e-300 is beyond long long (was undefined).
  SurfaceMesh m = triangle_at(Eigen::Vector3d(1.0, -2.0, 3.0));
  evtol::geometry::weld_vertices(m, 0.0);
  ASSERT_EQ(m.vertices_m.size(), 1u);
  EXPECT_EQ(m.vertices_m[0], Eigen::Vector3d(1.0, -2.0, 3.0));
  EXPECT_EQ(m.triangles[0], (std::array<int, 3>{0, 0, 0}));
}

TEST(SurfaceHostile, WeldingFarPointsKeepsDistinctOnesApart) {
  // Far cells are clamped to one index: their points still merge only by distance (the hash of
  // clamped cells multiplied past 2^63 in signed arithmetic, found by fuzzing the OBJ loader).
  SurfaceMesh m;
  m.vertices_m = {{4e200, 0, 0}, {4e200, 0, 0}, {-4e200, 1, 0}, {0, 0, 1e-290}};
  m.triangles = {{0, 2, 3}, {1, 2, 3}};
  evtol::geometry::weld_vertices(m, 1e-300);
  EXPECT_EQ(m.vertices_m.size(), 3u);
  EXPECT_EQ(m.triangles[0], m.triangles[1]);
}

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "evtol_surface_hostile";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

std::string load_error(const fs::path& file, bool closed) {
  evtol::config::MeshRef ref;
  ref.file = file;
  ref.closed = closed;
  try {
    (void)evtol::geometry::load_surface(ref);
  } catch (const evtol::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SurfaceHostile, ASurfaceWhoseTrianglesAllCollapseIsRefused) {
  const fs::path f =
      write_file("point.obj", "v 1 1 1\nv 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\nf 1 3 4\n");
  for (bool closed : {true, false}) {
    const std::string msg = load_error(f, closed);
    EXPECT_NE(msg.find(f.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("no triangle of non-zero size"), std::string::npos) << msg;
  }
}

TEST(SurfaceHostile, ANonFiniteVertexIsRefused) {
  const fs::path f = fs::path(EVTOL_TEST_DATA_DIR) / "config/meshes/nonfinite.stl";
  for (bool closed : {true, false}) {
    const std::string msg = load_error(f, closed);
    EXPECT_NE(msg.find("has a non-finite coordinate"), std::string::npos) << msg;
  }
}

TEST(SurfaceHostile, APlyHeaderWithoutEndHeaderIsRefusedNotLeftToHang) {
  // assimp 5.2 never returned on this (fuzz_surface_ply timeout); refused before assimp sees it.
  const fs::path f =
      write_file("no_end.ply",
                 "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                 "property float y\nproperty float z\nelement face 1\nproperty list "
                 "uchar int vertex_indices\nend_heYder\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const std::string msg = load_error(f, false);
  EXPECT_NE(msg.find(f.string() + ": the PLY header has no 'end_header' line"), std::string::npos)
      << msg;
  // A well-formed header still loads.
  const fs::path ok = fs::path(EVTOL_SOURCE_DIR) / "tests/fuzz/corpus/ply/cube_ascii.ply";
  EXPECT_EQ(load_error(ok, true), "");
}

// The fuzz findings whose files assimp 5.2 took down the process with (abort in its
// post-processing, a 22 GB allocation): each is now a located ConfigError before assimp reads it.
TEST(SurfaceHostile, PlyFilesThatTookAssimpDownAreLocatedErrors) {
  const fs::path dir = fs::path(EVTOL_SOURCE_DIR) / "tests/fuzz/corpus/ply";
  for (const char* name : {"abort_signed_uchar_count.ply", "abort_unknown_element_first.ply",
                           "oom_element_name_digits.ply"}) {
    const std::string msg = load_error(dir / name, true);
    EXPECT_EQ(msg.rfind((dir / name).string() + ":", 0), 0u) << name << ": " << msg;
  }
}

}  // namespace
