// Subsonic flow past a sphere (physics-reference §7.4) on three Gmsh tetrahedral grids (committed
// under tests/data/flow/, made from sphere.geo): surface Cp against incompressible potential flow,
// Cp = 1 - 9/4 sin^2(theta), away from the wake, the drag coefficient, and the standard Euler
// check, the entropy error s/s_inf - 1 (s = p / rho^gamma) in the wall cells, which a correct
// scheme keeps small and, apart from rounding of the dissipation, positive.
//
// The wall pressure is the one the scheme applies: the slip-wall face flux is [0, p_w S, 0], so
// p_w = F_momentum . S / |S|^2 per wall face (no extrapolation of a limited gradient).
//
// Scheme: MUSCL without a limiter on skewness-corrected Green-Gauss gradients (the 4-neighbour
// least-squares stencil amplifies and blows up unlimited: docs/flow-solver.md), SSP-RK3 with local
// time steps capped at 5x the smallest,
// started from the compressible potential flow (isentropic, the free-stream total enthalpy) instead
// of an impulsive start, whose pressure waves leave an entropy layer on the wall that needs
// thousands of iterations to wash out.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "evtol/flow/solver.hpp"
#include "evtol/mesh/msh_io.hpp"

using namespace evtol;

namespace {
constexpr double kMach = 0.3, kGamma = 1.4, kRadius = 0.5;
constexpr double kWakeDeg = 120.0;  ///< Cp is compared on theta <= 120 deg (front stagnation = 0)

struct SphereResult {
  std::string grid;
  int cells = 0, wall_faces = 0, iterations = 0;
  double residual_drop = 0, cp_err_max = 0, cp_err_mean = 0, cp_stag = 0, cd = 0, seconds = 0;
  double ds_wall_min = 0, ds_wall_max = 0;
  std::vector<std::pair<double, double>> theta_cp;  // degrees, Cp
  std::vector<std::array<double, 4>> history;       // iteration, residual drop, C_D, mean |dCp|
};

/// Potential flow past a sphere of radius a, phi = U x (1 + a^3 / (2 r^3)), with the isentropic
/// state of the free-stream total enthalpy: c^2 = c_inf^2 + (gamma-1)/2 (U^2 - |u|^2).
void potential_flow(const double* x, double* w) {
  const double a3 = kRadius * kRadius * kRadius;
  const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2], r = std::sqrt(r2), r5 = r2 * r2 * r;
  double u[3];
  for (int i = 0; i < 3; ++i)
    u[i] = kMach * ((i == 0 ? 1.0 + a3 / (2.0 * r2 * r) : 0.0) - 1.5 * a3 * x[0] * x[i] / r5);
  const double q2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
  const double t = 1.0 + 0.5 * (kGamma - 1.0) * (kMach * kMach - q2);  // T / T_inf, c_inf = 1
  w[0] = std::pow(t, 1.0 / (kGamma - 1.0));
  for (int i = 0; i < 3; ++i) w[1 + i] = u[i];
  w[4] = std::pow(t, kGamma / (kGamma - 1.0)) / kGamma;
}

struct WallFigures {
  double cp_err_max = 0, cp_err_mean = 0, cp_stag = 0, cd = 0;
};

WallFigures wall_figures(const mesh::TetMesh& m, int wall, const std::vector<double>& F,
                         std::vector<std::pair<double, double>>* theta_cp) {
  WallFigures r;
  const double pinf = 1.0 / kGamma, qinf = 0.5 * 1.0 * kMach * kMach;
  double fx = 0, n = 0, nstag = 0;
  const int b0 = m.boundary_tag_begin[static_cast<std::size_t>(wall)];
  const int b1 = m.boundary_tag_begin[static_cast<std::size_t>(wall) + 1];
  for (int b = b0; b < b1; ++b) {
    const std::size_t f = static_cast<std::size_t>(m.n_interior_faces + b);
    const double* xf = &m.face_centroid[3 * f];
    const double* S = &m.face_area[3 * f];  // out of the fluid = into the sphere
    const double S2 = S[0] * S[0] + S[1] * S[1] + S[2] * S[2];
    const double pw = (F[5 * f + 1] * S[0] + F[5 * f + 2] * S[1] + F[5 * f + 3] * S[2]) / S2;
    const double cp = (pw - pinf) / qinf;
    const double rad = std::sqrt(xf[0] * xf[0] + xf[1] * xf[1] + xf[2] * xf[2]);
    const double theta = std::acos(std::clamp(-xf[0] / rad, -1.0, 1.0));
    const double exact = 1.0 - 2.25 * std::sin(theta) * std::sin(theta);
    const double deg = theta * 180.0 / std::numbers::pi;
    if (theta_cp) theta_cp->emplace_back(deg, cp);
    if (deg <= kWakeDeg) {
      const double e = std::abs(cp - exact);
      r.cp_err_max = std::max(r.cp_err_max, e);
      r.cp_err_mean += e;
      n += 1;
    }
    if (deg <= 10.0) {
      r.cp_stag += cp;
      nstag += 1;
    }
    fx += (pw - pinf) * S[0];  // force on the body: (p - p_inf) times the area vector into it
  }
  r.cp_err_mean /= n;
  r.cp_stag /= nstag;
  r.cd = fx / (qinf * std::numbers::pi * kRadius * kRadius);
  return r;
}

SphereResult run_sphere(const std::string& grid, int iterations) {
  const auto t0 = std::chrono::steady_clock::now();
  const mesh::TetMesh m = mesh::read_msh(std::string(EVTOL_TEST_DATA_DIR) + "/flow/" + grid);
  flow::BoundaryCondition ff;
  ff.type = flow::BcType::farfield;
  ff.rho = 1.0;
  ff.vel[0] = kMach;
  ff.p = 1.0 / kGamma;  // non-dimensional: rho_inf = 1, c_inf = 1
  std::vector<flow::BoundaryCondition> bcs(m.boundary_names.size(), ff);
  const int wall = m.boundary_index("wall_sphere");
  EXPECT_GE(wall, 0);
  bcs[static_cast<std::size_t>(wall)].type = flow::BcType::slip_wall;
  flow::SchemeOptions sch;
  sch.gradient = flow::Gradient::green_gauss;
  sch.gg_corrections = 2;
  sch.limiter = flow::Limiter::none;
  flow::EulerSolver s(m, sch, bcs);
  s.set_primitive(potential_flow);
  flow::TimeOptions to;
  to.integrator = flow::Integrator::ssp_rk3;
  to.local_time_step = true;
  to.cfl = 0.8;
  // cap local dt at 5x the smallest cell's: uncapped, the pseudo-time iteration keeps oscillating
  // (C_D +-0.1 on the fine grid for ever); capped, it settles like time-accurate stepping
  to.local_dt_max_ratio = 5.0;
  SphereResult r;
  r.grid = grid;
  r.cells = m.n_cells();
  r.wall_faces = m.boundary_tag_begin[static_cast<std::size_t>(wall) + 1] -
                 m.boundary_tag_begin[static_cast<std::size_t>(wall)];
  double res0 = 0;
  for (int it = 0; it < iterations; ++it) {
    const auto info = s.step(to);
    res0 = std::max(res0, info.density_residual);
    r.residual_drop = info.density_residual / res0;
    r.iterations = it + 1;
    if (it % 50 == 0 || it + 1 == iterations) {
      // the face fluxes are those of the step's first stage: the state before this step
      const WallFigures w = wall_figures(m, wall, s.face_fluxes(), nullptr);
      r.history.push_back({static_cast<double>(it), r.residual_drop, w.cd, w.cp_err_mean});
    }
  }
  std::vector<double> R(5 * static_cast<std::size_t>(m.n_cells()));
  s.residual(s.q().data(), R.data());  // refreshes the face fluxes
  const WallFigures w = wall_figures(m, wall, s.face_fluxes(), &r.theta_cp);
  r.cp_err_max = w.cp_err_max;
  r.cp_err_mean = w.cp_err_mean;
  r.cp_stag = w.cp_stag;
  r.cd = w.cd;
  // entropy error in the wall cells
  const auto prim = s.primitive();
  const double s_inf = (1.0 / kGamma) / std::pow(1.0, kGamma);
  r.ds_wall_min = 1e300;
  r.ds_wall_max = -1e300;
  const int b0 = m.boundary_tag_begin[static_cast<std::size_t>(wall)];
  for (int b = b0; b < b0 + r.wall_faces; ++b) {
    const double* wc =
        &prim[5 * static_cast<std::size_t>(
                      m.face_owner[static_cast<std::size_t>(m.n_interior_faces + b)])];
    const double ds = wc[4] / std::pow(wc[0], kGamma) / s_inf - 1.0;
    r.ds_wall_min = std::min(r.ds_wall_min, ds);
    r.ds_wall_max = std::max(r.ds_wall_max, ds);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}
}  // namespace

TEST(EulerSphere, CpAgainstPotentialFlowAndDragFalls) {
  std::vector<SphereResult> res;
  res.push_back(run_sphere("sphere_h0.1.msh", 1000));
  res.push_back(run_sphere("sphere_h0.072.msh", 1500));
  res.push_back(run_sphere("sphere_h0.05.msh", 1500));
  std::printf(
      "sphere M = 0.3, MUSCL (no limiter) on corrected Green-Gauss gradients, SSP-RK3 (CFL 0.8), "
      "local dt capped at 5 x min, from potential flow, wall Cp from the wall flux\n");
  std::printf("%8s %6s %6s %10s %9s %14s %14s %9s %10s %10s %7s\n", "cells", "wallf", "iters",
              "res.drop", "Cp(0-10)", "mean|dCp|<120", "max|dCp|<120", "C_D", "ds_w min",
              "ds_w max", "time_s");
  for (const auto& r : res)
    std::printf("%8d %6d %6d %10.2e %9.4f %14.4f %14.4f %9.4f %10.2e %10.2e %7.1f\n", r.cells,
                r.wall_faces, r.iterations, r.residual_drop, r.cp_stag, r.cp_err_mean, r.cp_err_max,
                r.cd, r.ds_wall_min, r.ds_wall_max, r.seconds);
  if (const char* out = std::getenv("EVTOL_SPHERE_CP_OUT")) {
    if (FILE* fp = std::fopen(out, "w")) {
      for (const auto& r : res) {
        std::fprintf(fp, "# %s\n", r.grid.c_str());
        for (auto [t, cp] : r.theta_cp) std::fprintf(fp, "%.4f %.5f\n", t, cp);
        std::fprintf(fp, "\n\n");
      }
      std::fclose(fp);
    }
  }
  if (const char* out = std::getenv("EVTOL_SPHERE_HISTORY_OUT")) {
    if (FILE* fp = std::fopen(out, "w")) {
      for (const auto& r : res) {
        std::fprintf(fp, "# %s: iteration, density residual drop, C_D, mean |dCp| (theta <= 120)\n",
                     r.grid.c_str());
        for (const auto& h : r.history)
          std::fprintf(fp, "%g %.4e %.5f %.5f\n", h[0], h[1], h[2], h[3]);
        std::fprintf(fp, "\n\n");
      }
      std::fclose(fp);
    }
  }
  // Steady: C_D and mean |dCp| on a plateau over the last 500 iterations (C_D within 0.01, a third
  // of the fine-grid value and half its step from the medium grid; mean |dCp| within 0.005), and
  // the density residual down by 1e-2 (measured: 2.3e-3, 1.3e-3, 4.6e-3).
  for (const auto& r : res) {
    double cd_lo = 1e300, cd_hi = -1e300, e_lo = 1e300, e_hi = -1e300;
    for (const auto& h : r.history)
      if (h[0] >= r.iterations - 500) {
        cd_lo = std::min(cd_lo, h[2]);
        cd_hi = std::max(cd_hi, h[2]);
        e_lo = std::min(e_lo, h[3]);
        e_hi = std::max(e_hi, h[3]);
      }
    std::printf("%s: last 500 iterations C_D %.4f .. %.4f, mean |dCp| %.4f .. %.4f\n",
                r.grid.c_str(), cd_lo, cd_hi, e_lo, e_hi);
    EXPECT_LT(cd_hi - cd_lo, 0.01) << r.grid;
    EXPECT_LT(e_hi - e_lo, 0.005) << r.grid;
    EXPECT_LT(r.residual_drop, 1e-2) << r.grid;
  }
  // Fine grid against potential flow (theta <= 120 deg; tolerances from the measured 0.037 / 0.23
  // mean / max and C_D = 0.03, with margin for the plateau's wobble):
  const SphereResult& f = res.back();
  EXPECT_NEAR(f.cp_stag, 1.0227, 0.1);  // the incompressible average over theta <= 10 deg is ~0.97
  EXPECT_LT(f.cp_err_mean, 0.05);
  EXPECT_LT(f.cp_err_max, 0.35);
  EXPECT_LT(std::abs(f.cd), 0.05);
  // entropy error: small, shrinking with the grid; negative values smaller than the positive ones
  EXPECT_GT(f.ds_wall_min, -2e-3);
  // Refinement: C_D (numerical drag from the entropy made at the wall), mean |dCp| and the largest
  // wall entropy error all fall grid by grid.
  for (std::size_t i = 1; i < res.size(); ++i) {
    EXPECT_LT(std::abs(res[i].cd), std::abs(res[i - 1].cd)) << res[i].grid;
    EXPECT_LT(res[i].cp_err_mean, res[i - 1].cp_err_mean) << res[i].grid;
    EXPECT_LT(res[i].ds_wall_max, res[i - 1].ds_wall_max) << res[i].grid;
  }
}
