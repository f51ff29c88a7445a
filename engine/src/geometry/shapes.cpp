// Parametric closed surfaces: NACA 4-digit blades, superellipsoids and capsules.
#include "evtol/geometry/shapes.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>

#include "evtol/geometry/mesh_tools.hpp"

namespace evtol::geometry {
namespace {

void orient_outward(SurfaceMesh& m) {
  if (m.enclosed_volume_m3() < 0.0) flip_orientation(m);
}

/// Closed surface from rings of equal size between a south and a north pole.
SurfaceMesh loft_with_poles(const std::string& name, const Eigen::Vector3d& south,
                            const std::vector<std::vector<Eigen::Vector3d>>& rings,
                            const Eigen::Vector3d& north) {
  SurfaceMesh m;
  m.name = name;
  const int n = static_cast<int>(rings.front().size());
  const int nr = static_cast<int>(rings.size());
  m.vertices_m.push_back(south);
  for (const auto& ring : rings) m.vertices_m.insert(m.vertices_m.end(), ring.begin(), ring.end());
  m.vertices_m.push_back(north);
  const int north_i = 1 + nr * n;
  auto at = [n](int r, int i) { return 1 + r * n + (i % n); };
  for (int i = 0; i < n; ++i) m.triangles.push_back({0, at(0, i + 1), at(0, i)});
  for (int r = 0; r + 1 < nr; ++r) {
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({at(r, i), at(r, i + 1), at(r + 1, i + 1)});
      m.triangles.push_back({at(r, i), at(r + 1, i + 1), at(r + 1, i)});
    }
  }
  for (int i = 0; i < n; ++i) m.triangles.push_back({at(nr - 1, i), at(nr - 1, i + 1), north_i});
  orient_outward(m);
  return m;
}

double spow(double base, double e) { return std::copysign(std::pow(std::abs(base), e), base); }

}  // namespace

// --- NACA 4-digit (Abbott & von Doenhoff, "Theory of Wing Sections", 1959, §6.4) -------------

Naca4 Naca4::parse(const std::string& designation) {
  std::string digits;
  for (char c : designation)
    if (std::isdigit(static_cast<unsigned char>(c))) digits += c;
  std::string letters;
  for (char c : designation)
    if (std::isalpha(static_cast<unsigned char>(c))) letters += static_cast<char>(std::tolower(c));
  if (digits.size() != 4 || !(letters.empty() || letters == "naca")) {
    throw std::invalid_argument("expected a NACA 4-digit designation like '0012' or 'NACA 4412', got '" +
                                designation + "'");
  }
  Naca4 s;
  s.max_camber = (digits[0] - '0') / 100.0;
  s.camber_pos = (digits[1] - '0') / 10.0;
  s.thickness = std::stoi(digits.substr(2)) / 100.0;
  if (s.thickness <= 0.0) throw std::invalid_argument("NACA '" + designation + "' has zero thickness");
  if (s.max_camber > 0.0 && s.camber_pos <= 0.0) {
    throw std::invalid_argument("NACA '" + designation + "': cambered section needs a camber position");
  }
  return s;
}

double Naca4::half_thickness(double x) const {
  // y_t = 5t(0.2969√x − 0.1260x − 0.3516x² + 0.2843x³ − 0.1036x⁴), closed trailing edge.
  return 5.0 * thickness *
         (0.2969 * std::sqrt(x) - 0.1260 * x - 0.3516 * x * x + 0.2843 * x * x * x -
          0.1036 * x * x * x * x);
}

double Naca4::camber(double x) const {
  const double m = max_camber, p = camber_pos;
  if (m == 0.0) return 0.0;
  return x < p ? m / (p * p) * (2 * p * x - x * x)
               : m / ((1 - p) * (1 - p)) * ((1 - 2 * p) + 2 * p * x - x * x);
}

double Naca4::camber_slope(double x) const {
  const double m = max_camber, p = camber_pos;
  if (m == 0.0) return 0.0;
  return x < p ? 2 * m / (p * p) * (p - x) : 2 * m / ((1 - p) * (1 - p)) * (p - x);
}

Eigen::Vector2d Naca4::surface(double x, bool upper) const {
  const double yt = half_thickness(x);
  const double th = std::atan(camber_slope(x));
  const double s = upper ? 1.0 : -1.0;
  return {x - s * yt * std::sin(th), camber(x) + s * yt * std::cos(th)};
}

double Naca4::zero_lift_angle_rad() const {
  // Thin-aerofoil theory: α_L0 = −(1/π) ∫_0^π (dz/dx)(cos θ0 − 1) dθ0, x = (1 − cos θ0)/2
  // (Anderson, "Fundamentals of Aerodynamics", eq. 4.61). Midpoint rule.
  const int n = 4000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = M_PI * (i + 0.5) / n;
    sum += camber_slope(0.5 * (1 - std::cos(t))) * (std::cos(t) - 1.0);
  }
  return -sum * (M_PI / n) / M_PI;
}

// --- Blades -----------------------------------------------------------------------------------

double BladeSpec::chord_m(double r) const {
  const double f = (r - root_cutout) / (1.0 - root_cutout);
  return chord_root_m + (chord_tip_m - chord_root_m) * f;
}

double BladeSpec::pitch_rad(double r) const {
  if (ideal_twist) return pitch_75_rad * 0.75 / r;  // θ r = const (Leishman 2006, §3.3.4)
  return pitch_75_rad + twist_rad * (r - 0.75);     // linear twist θ = θ_75 + θ_tw (r − 0.75)
}

std::vector<SurfaceMesh> make_blades(const BladeSpec& spec) {
  const int n = std::max(spec.chord_points, 4);
  const int m_ring = 2 * n;  // TE, upper TE→LE, LE, lower LE→TE
  const int ns = std::max(spec.stations, 2);
  // Section outline in chord units, in the loop order described above.
  std::vector<Eigen::Vector2d> outline(m_ring);
  auto xi = [n](int i) { return 0.5 * (1.0 - std::cos(M_PI * i / n)); };
  outline[0] = spec.section.surface(1.0, true);
  for (int k = 1; k < n; ++k) outline[k] = spec.section.surface(xi(n - k), true);
  outline[n] = spec.section.surface(0.0, true);
  for (int k = n + 1; k < m_ring; ++k) outline[k] = spec.section.surface(xi(k - n), false);

  std::vector<SurfaceMesh> blades;
  for (int b = 0; b < spec.blade_count; ++b) {
    const double psi = 2.0 * M_PI * b / spec.blade_count;
    const Eigen::Vector3d e_r(std::cos(psi), std::sin(psi), 0.0);
    // Direction of motion of the blade: ω × r with ω = spin·e_z.
    const Eigen::Vector3d e_t = spec.spin_direction * Eigen::Vector3d(-std::sin(psi), std::cos(psi), 0.0);
    const Eigen::Vector3d e_z = Eigen::Vector3d::UnitZ();
    SurfaceMesh m;
    m.name = "blade_" + std::to_string(b + 1);
    for (int j = 0; j < ns; ++j) {
      const double r = spec.root_cutout +
                       (1.0 - spec.root_cutout) * 0.5 * (1.0 - std::cos(M_PI * j / (ns - 1)));
      const double c = spec.chord_m(r);
      const double th = spec.pitch_rad(r);
      for (const auto& q : outline) {
        const double u = (spec.pitch_axis - q.x()) * c;  // towards the leading edge
        const double v = q.y() * c;
        const double u2 = u * std::cos(th) - v * std::sin(th);
        const double v2 = u * std::sin(th) + v * std::cos(th);
        m.vertices_m.push_back(r * spec.radius_m * e_r + u2 * e_t + v2 * e_z);
      }
    }
    auto at = [m_ring](int j, int k) { return j * m_ring + (k % m_ring); };
    for (int j = 0; j + 1 < ns; ++j)
      for (int k = 0; k < m_ring; ++k) {
        m.triangles.push_back({at(j, k), at(j, k + 1), at(j + 1, k + 1)});
        m.triangles.push_back({at(j, k), at(j + 1, k + 1), at(j + 1, k)});
      }
    // Flat caps, triangulated as a ladder between upper and lower points at the same x.
    auto cap = [&](int j, bool reverse) {
      std::vector<std::array<int, 3>> tris;
      tris.push_back({at(j, 0), at(j, 1), at(j, m_ring - 1)});
      for (int k = 1; k <= n - 2; ++k) {
        tris.push_back({at(j, k), at(j, k + 1), at(j, m_ring - k - 1)});
        tris.push_back({at(j, k), at(j, m_ring - k - 1), at(j, m_ring - k)});
      }
      tris.push_back({at(j, n - 1), at(j, n), at(j, n + 1)});
      for (auto t : tris) {
        if (reverse) std::swap(t[1], t[2]);
        m.triangles.push_back(t);
      }
    };
    cap(0, true);
    cap(ns - 1, false);
    orient_outward(m);
    blades.push_back(std::move(m));
  }
  return blades;
}

// --- Body primitives --------------------------------------------------------------------------

double superellipsoid_value(const Eigen::Vector3d& p, const Eigen::Vector3d& center_m,
                            const Eigen::Vector3d& semi_axes_m, double exponent) {
  const Eigen::Vector3d q = (p - center_m).cwiseQuotient(semi_axes_m).cwiseAbs();
  return std::pow(q.x(), exponent) + std::pow(q.y(), exponent) + std::pow(q.z(), exponent);
}

SurfaceMesh make_superellipsoid(const std::string& name, const Eigen::Vector3d& center_m,
                                const Eigen::Vector3d& semi_axes_m, double exponent, int n_azimuth,
                                int n_polar) {
  // Barr's parametrisation with ε = 2/n: x = a C(φ)C(θ), y = b C(φ)S(θ), z = c S(φ).
  const double e = 2.0 / exponent;
  std::vector<std::vector<Eigen::Vector3d>> rings;
  for (int i = 1; i < n_polar; ++i) {
    const double phi = -M_PI / 2 + M_PI * i / n_polar;
    std::vector<Eigen::Vector3d> ring;
    for (int k = 0; k < n_azimuth; ++k) {
      const double th = 2 * M_PI * k / n_azimuth;
      ring.push_back(center_m + Eigen::Vector3d(semi_axes_m.x() * spow(std::cos(phi), e) * spow(std::cos(th), e),
                                                semi_axes_m.y() * spow(std::cos(phi), e) * spow(std::sin(th), e),
                                                semi_axes_m.z() * spow(std::sin(phi), e)));
    }
    rings.push_back(std::move(ring));
  }
  return loft_with_poles(name, center_m - semi_axes_m.z() * Eigen::Vector3d::UnitZ(), rings,
                         center_m + semi_axes_m.z() * Eigen::Vector3d::UnitZ());
}

SurfaceMesh make_capsule(const std::string& name, const Eigen::Vector3d& p0_m,
                         const Eigen::Vector3d& p1_m, double radius_m, int n_around,
                         int n_cap_rings, int n_length) {
  const Eigen::Vector3d d = (p1_m - p0_m).normalized();
  const Eigen::Vector3d helper =
      std::abs(d.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d u = d.cross(helper).normalized();
  const Eigen::Vector3d v = d.cross(u);
  std::vector<std::vector<Eigen::Vector3d>> rings;
  auto ring_at = [&](const Eigen::Vector3d& c, double phi) {
    std::vector<Eigen::Vector3d> ring;
    for (int k = 0; k < n_around; ++k) {
      const double th = 2 * M_PI * k / n_around;
      ring.push_back(c + radius_m * (std::sin(phi) * d +
                                     std::cos(phi) * (std::cos(th) * u + std::sin(th) * v)));
    }
    return ring;
  };
  for (int i = 1; i <= n_cap_rings; ++i) rings.push_back(ring_at(p0_m, -M_PI / 2 + M_PI / 2 * i / n_cap_rings));
  for (int i = 1; i < n_length; ++i)
    rings.push_back(ring_at(p0_m + (p1_m - p0_m) * (static_cast<double>(i) / n_length), 0.0));
  for (int i = 0; i < n_cap_rings; ++i) rings.push_back(ring_at(p1_m, M_PI / 2 * i / n_cap_rings));
  return loft_with_poles(name, p0_m - radius_m * d, rings, p1_m + radius_m * d);
}

}  // namespace evtol::geometry
