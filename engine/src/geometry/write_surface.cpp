// write_surface: binary STL, OBJ (one group per part) and ASCII PLY, written atomically.
#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>

#include "evtol/core/error.hpp"
#include "evtol/core/io.hpp"
#include "evtol/geometry/surface_mesh.hpp"

namespace evtol::geometry {
namespace {

void put_f32(std::string& out, float v) {
  char b[4];
  std::memcpy(b, &v, 4);  // little-endian hosts only (x86-64, aarch64)
  out.append(b, 4);
}

std::string stl_binary(const std::vector<SurfaceMesh>& parts) {
  std::string out;
  std::string header = "evtolsim binary STL:";
  for (const auto& p : parts) header += " " + p.name;
  header.resize(80, ' ');
  out += header;
  std::uint32_t n = 0;
  for (const auto& p : parts) n += static_cast<std::uint32_t>(p.triangles.size());
  char nb[4];
  std::memcpy(nb, &n, 4);
  out.append(nb, 4);
  out.reserve(out.size() + 50ull * n);
  for (const auto& p : parts) {
    for (const auto& t : p.triangles) {
      const auto& a = p.vertices_m[t[0]];
      const auto& b = p.vertices_m[t[1]];
      const auto& c = p.vertices_m[t[2]];
      Eigen::Vector3d nrm = (b - a).cross(c - a);
      if (nrm.norm() > 0) nrm.normalize();
      for (int k = 0; k < 3; ++k) put_f32(out, static_cast<float>(nrm[k]));
      for (const auto* v : {&a, &b, &c})
        for (int k = 0; k < 3; ++k) put_f32(out, static_cast<float>((*v)[k]));
      out.append(2, '\0');
    }
  }
  return out;
}

std::string obj_text(const std::vector<SurfaceMesh>& parts) {
  std::string out = "# evtolsim surface (metres)\n";
  std::size_t base = 1;
  for (const auto& p : parts) {
    out += fmt::format("g {}\n", p.name.empty() ? "part" : p.name);
    for (const auto& v : p.vertices_m) out += fmt::format("v {:.6f} {:.6f} {:.6f}\n", v.x(), v.y(), v.z());
    for (const auto& t : p.triangles)
      out += fmt::format("f {} {} {}\n", t[0] + base, t[1] + base, t[2] + base);
    base += p.vertices_m.size();
  }
  return out;
}

std::string ply_text(const std::vector<SurfaceMesh>& parts) {
  std::size_t nv = 0, nt = 0;
  for (const auto& p : parts) {
    nv += p.vertices_m.size();
    nt += p.triangles.size();
  }
  std::string out = fmt::format(
      "ply\nformat ascii 1.0\ncomment evtolsim surface (metres)\nelement vertex {}\nproperty "
      "float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int "
      "vertex_indices\nend_header\n",
      nv, nt);
  for (const auto& p : parts)
    for (const auto& v : p.vertices_m) out += fmt::format("{:.6f} {:.6f} {:.6f}\n", v.x(), v.y(), v.z());
  std::size_t base = 0;
  for (const auto& p : parts) {
    for (const auto& t : p.triangles)
      out += fmt::format("3 {} {} {}\n", t[0] + base, t[1] + base, t[2] + base);
    base += p.vertices_m.size();
  }
  return out;
}

}  // namespace

void write_surface(const std::vector<SurfaceMesh>& parts, const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::string content;
  if (ext == ".stl") {
    content = stl_binary(parts);
  } else if (ext == ".obj") {
    content = obj_text(parts);
  } else if (ext == ".ply") {
    content = ply_text(parts);
  } else {
    throw RuntimeError(fmt::format("{}: cannot write surface: unsupported extension '{}' (expected "
                                   ".stl, .obj or .ply)",
                                   path, ext));
  }
  io::write_file_atomic(path, content);
}

}  // namespace evtol::geometry
