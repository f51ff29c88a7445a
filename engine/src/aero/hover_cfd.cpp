// Isolated-rotor hover by CFD (evtol/aero/hover_cfd.hpp).
#include "evtol/aero/hover_cfd.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "evtol/core/error.hpp"
#include "evtol/flow/integrators.hpp"
#include "evtol/flow/layout.hpp"
#include "evtol/flow/rotating_frame.hpp"

namespace evtol::aero {

namespace {

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const std::string& key, const std::string& what) {
  if (!ok) throw ConfigError(SourceLocation{}, key, what);
}

}  // namespace

void check_rotor_options(const HoverCfdOptions& o) {
  require(o.omega_rad_s > 0 && std::isfinite(o.omega_rad_s), "omega_rad_s",
          fmt::format("rotor speed must be positive and finite, got {} rad/s", o.omega_rad_s));
  require(o.spin == 1 || o.spin == -1, "spin",
          fmt::format("spin must be +1 or -1, got {}", o.spin));
  require(o.radius_m > 0, "radius_m",
          fmt::format("rotor radius must be positive, got {} m", o.radius_m));
  require(o.air_density_kg_m3 > 0 && o.air_pressure_Pa > 0, "air",
          fmt::format("air density and pressure must be positive, got {} kg/m^3, {} Pa",
                      o.air_density_kg_m3, o.air_pressure_Pa));
  require(o.farfield == flow::BcType::farfield || o.farfield == flow::BcType::pressure_farfield,
          "farfield", "the far field must be farfield or pressure_farfield");
  require(o.outflow == flow::BcType::farfield || o.outflow == flow::BcType::pressure_farfield,
          "outflow", "the outflow far field must be farfield or pressure_farfield");
}

namespace {

/// The steady solve's own options besides check_rotor_options'.
void check_steady_options(const HoverCfdOptions& o) {
  check_rotor_options(o);
  require(o.cfl > 0 && o.cfl <= 2.0, "cfl", fmt::format("CFL must be in (0, 2], got {}", o.cfl));
  require(o.iterations > 0, "iterations",
          fmt::format("iterations must be positive, got {}", o.iterations));
  require(o.local_dt_max_ratio == 0.0 || o.local_dt_max_ratio >= 1.0, "local_dt_max_ratio",
          fmt::format("the local time-step cap must be 0 (none) or >= 1, got {}",
                      o.local_dt_max_ratio));
  require(o.report_every > 0 && o.window > 0, "report_every",
          "report_every and window must be positive");
}

int wall_tag(const mesh::TetMesh& g, const std::string& wall) {
  for (std::size_t t = 0; t < g.boundary_names.size(); ++t)
    if (g.boundary_names[t] == wall) return static_cast<int>(t);
  std::string names;
  for (const auto& n : g.boundary_names) names += (names.empty() ? "" : ", ") + n;
  throw ConfigError(SourceLocation{}, "wall",
                    fmt::format("the grid has no boundary '{}' (it has: {})", wall, names));
}

}  // namespace

void hover_wall_pressures(const flow::EulerSolver& s, const std::string& wall,
                          std::vector<double>& p) {
  const int tag = wall_tag(s.mesh(), wall);
  const auto& g = s.mesh();
  const auto& F = s.face_fluxes();
  // the area vectors as placed: on a moving grid the flux is F . S of the current configuration
  const double* area = s.geometry().face_area();
  const std::int32_t nb = g.n_boundary_faces();
  p.assign(static_cast<std::size_t>(nb), 0.0);
  for (std::int32_t b = 0; b < nb; ++b) {
    if (g.boundary_face_tag[b] != tag) continue;
    const std::int32_t f = g.n_interior_faces + b;
    const double* S = &area[3 * static_cast<std::size_t>(f)];
    const double* Ff = &F[flow::StateLayout::at(f, 0)];
    const double s2 = S[0] * S[0] + S[1] * S[1] + S[2] * S[2];
    p[b] = (Ff[1] * S[0] + Ff[2] * S[1] + Ff[3] * S[2]) / s2;
  }
}

std::vector<flow::BoundaryCondition> hover_boundaries(const mesh::TetMesh& grid,
                                                      const HoverCfdOptions& opt) {
  const int tag = wall_tag(grid, opt.wall);
  std::vector<flow::BoundaryCondition> bcs(grid.boundary_names.size());
  for (std::size_t t = 0; t < bcs.size(); ++t) {
    if (static_cast<int>(t) == tag) {
      bcs[t].type = flow::BcType::slip_wall;
    } else {
      // still air (absolute frame)
      bcs[t].type = grid.boundary_names[t] == "farfield_outflow" ? opt.outflow : opt.farfield;
      bcs[t].rho = opt.air_density_kg_m3;
      bcs[t].p = opt.air_pressure_Pa;
    }
  }
  return bcs;
}

double bem_hover_ct(double sigma, double a, double theta75) {
  // C_T = k (theta - 1.5 sqrt(C_T / 2)), k = sigma a / 6: a quadratic in x = sqrt(C_T)
  const double k = sigma * a / 6.0, b = 1.5 * k / std::sqrt(2.0);
  const double x = 0.5 * (-b + std::sqrt(b * b + 4.0 * k * theta75));
  return x > 0 ? x * x : 0.0;
}

HoverLoads integrate_hover_loads(const mesh::TetMesh& g, const std::vector<double>& wall_p,
                                 const HoverCfdOptions& o) {
  const int tag = wall_tag(g, o.wall);
  double fz = 0.0, mz = 0.0;
  for (std::int32_t b = 0; b < g.n_boundary_faces(); ++b) {
    if (g.boundary_face_tag[b] != tag) continue;
    const std::size_t f = static_cast<std::size_t>(g.n_interior_faces + b);
    const double* S = &g.face_area[3 * f];
    const double* c = &g.face_centroid[3 * f];
    const double dp = wall_p[static_cast<std::size_t>(b)] - o.air_pressure_Pa;
    fz += dp * S[2];
    mz += dp * (c[0] * S[1] - c[1] * S[0]);  // (c x dp S) . z
  }
  HoverLoads L;
  L.thrust_N = fz;
  L.torque_N_m = -o.spin * mz;  // the air's moment opposes the rotation about spin * z
  const double R = o.radius_m, vt = o.omega_rad_s * R;
  const double qA = o.air_density_kg_m3 * kPi * R * R * vt * vt;
  L.ct = L.thrust_N / qA;
  L.cq = L.torque_N_m / (qA * R);
  L.fm = (L.ct > 0 && L.cq > 0) ? std::pow(L.ct, 1.5) / (std::sqrt(2.0) * L.cq) : 0.0;
  return L;
}

HoverCfdResult solve_hover(const mesh::TetMesh& grid, const HoverCfdOptions& opt,
                           const std::function<void(const HoverSample&)>& on_sample,
                           const HoverObserver& on_iteration) {
  check_steady_options(opt);
  if (opt.threads > 0) flow::set_num_threads(opt.threads);
  flow::EulerSolver s(grid, opt.scheme, hover_boundaries(grid, opt));
  const double rho = opt.air_density_kg_m3, p = opt.air_pressure_Pa;
  const double R = opt.radius_m;
  const double vh = opt.omega_rad_s * R * std::sqrt(std::max(opt.initial_inflow_ct, 0.0) / 2.0);
  s.set_primitive([&](const double* x, double* w) {
    w[0] = rho;
    w[1] = w[2] = w[3] = 0.0;
    w[4] = p;
    if (vh > 0 && std::hypot(x[0], x[1]) < R) w[3] = -vh * (1.0 - x[2] / std::hypot(x[2], R));
  });
  flow::RotatingFrame frame({0.0, 0.0, opt.spin * opt.omega_rad_s}, {0.0, 0.0, 0.0});
  frame.attach(s);
  flow::TimeOptions t;
  t.integrator = flow::Integrator::ssp_rk3;
  t.cfl = opt.cfl;
  t.local_time_step = true;
  t.local_dt_max_ratio = opt.local_dt_max_ratio;

  HoverCfdResult res;
  res.cells = s.n_cells();
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  for (int it = 1; it <= opt.iterations; ++it) {
    const flow::StepInfo info = s.step(t);
    res.iterations = it;
    if (on_iteration) on_iteration(it, s);
    const bool late = opt.max_wall_s > 0 && seconds() > opt.max_wall_s;
    if (it % opt.report_every != 0 && it != opt.iterations && !late) continue;
    hover_wall_pressures(s, opt.wall, res.wall_pressure_Pa);
    HoverSample smp;
    smp.iteration = it;
    smp.density_residual = info.density_residual;
    smp.loads = integrate_hover_loads(grid, res.wall_pressure_Pa, opt);
    smp.wall_s = seconds();
    res.history.push_back(smp);
    if (on_sample) on_sample(smp);
    if (late) {
      res.out_of_time = true;
      break;
    }
    if (opt.ct_tolerance > 0 && it >= opt.min_iterations) {
      // the sample `window` iterations back
      const int back = opt.window / opt.report_every;
      if (static_cast<int>(res.history.size()) > back) {
        const double ct_old = res.history[res.history.size() - 1 - back].loads.ct;
        if (std::abs(smp.loads.ct - ct_old) <= opt.ct_tolerance * std::abs(smp.loads.ct)) {
          res.converged = true;
          break;
        }
      }
    }
  }
  hover_wall_pressures(s, opt.wall, res.wall_pressure_Pa);
  res.loads = integrate_hover_loads(grid, res.wall_pressure_Pa, opt);
  res.wall_s = seconds();
  res.s_per_iteration = res.wall_s / std::max(res.iterations, 1);
  return res;
}

std::vector<CpPoint> chordwise_cp(const mesh::TetMesh& g, const std::vector<double>& wall_p,
                                  const HoverCfdOptions& o, double r_over_R, double psi) {
  const int tag = wall_tag(g, o.wall);
  const double rs = r_over_R * o.radius_m;
  const double er[2] = {std::cos(psi), std::sin(psi)};
  const double et[2] = {-o.spin * std::sin(psi), o.spin * std::cos(psi)};  // direction of motion
  struct Cut {
    double t, z, p, nt, nz;  // in-plane position (along the motion, up), pressure, outward normal
  };
  std::vector<Cut> cuts;
  for (std::int32_t b = 0; b < g.n_boundary_faces(); ++b) {
    if (g.boundary_face_tag[b] != tag) continue;
    const std::size_t f = static_cast<std::size_t>(g.n_interior_faces + b);
    const double* c = &g.face_centroid[3 * f];
    if (c[0] * er[0] + c[1] * er[1] <= 0.0) continue;
    if (std::abs(c[0] * et[0] + c[1] * et[1]) > c[0] * er[0] + c[1] * er[1]) continue;  // > 45 deg
    double x[3][3], r[3];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t n = g.face_nodes[3 * f + static_cast<std::size_t>(k)];
      for (int d = 0; d < 3; ++d) x[k][d] = g.node_xyz[3 * static_cast<std::size_t>(n) + d];
      r[k] = std::hypot(x[k][0], x[k][1]) - rs;
    }
    double pts[2][3];
    int np = 0;
    for (int k = 0; k < 3 && np < 2; ++k) {
      const int l = (k + 1) % 3;
      if ((r[k] < 0) == (r[l] < 0)) continue;
      const double a = r[k] / (r[k] - r[l]);
      for (int d = 0; d < 3; ++d) pts[np][d] = x[k][d] + a * (x[l][d] - x[k][d]);
      ++np;
    }
    if (np < 2) continue;
    double m[3];
    for (int d = 0; d < 3; ++d) m[d] = 0.5 * (pts[0][d] + pts[1][d]);
    const double* S = &g.face_area[3 * f];  // out of the fluid: -S is the blade's outward normal
    cuts.push_back({m[0] * et[0] + m[1] * et[1], m[2], wall_p[static_cast<std::size_t>(b)],
                    -(S[0] * et[0] + S[1] * et[1]), -S[2]});
  }
  std::vector<CpPoint> out;
  if (cuts.size() < 4) return out;
  // chord: the farthest pair of cut points; the leading edge is the one ahead in the motion
  std::size_t ia = 0, ib = 0;
  double dmax = -1.0;
  for (std::size_t i = 0; i < cuts.size(); ++i)
    for (std::size_t j = i + 1; j < cuts.size(); ++j) {
      const double d = std::hypot(cuts[i].t - cuts[j].t, cuts[i].z - cuts[j].z);
      if (d > dmax) {
        dmax = d;
        ia = i;
        ib = j;
      }
    }
  if (cuts[ib].t > cuts[ia].t) std::swap(ia, ib);
  const Cut le = cuts[ia], te = cuts[ib];
  const double ct = te.t - le.t, cz = te.z - le.z, c2 = ct * ct + cz * cz;
  const double nct = -cz, ncz = ct;  // chord normal; pick the one pointing up (+z-ish)
  const double sgn = ncz >= 0 ? 1.0 : -1.0;
  const double qdyn = 0.5 * o.air_density_kg_m3 * std::pow(o.omega_rad_s * rs, 2);
  for (const auto& k : cuts) {
    CpPoint q;
    q.x_over_c = ((k.t - le.t) * ct + (k.z - le.z) * cz) / c2;
    q.cp = (k.p - o.air_pressure_Pa) / qdyn;
    q.upper = sgn * (k.nt * nct + k.nz * ncz) > 0;
    out.push_back(q);
  }
  std::sort(out.begin(), out.end(), [](const CpPoint& a, const CpPoint& b) {
    return a.upper != b.upper ? a.upper > b.upper : a.x_over_c < b.x_over_c;
  });
  return out;
}

}  // namespace evtol::aero
