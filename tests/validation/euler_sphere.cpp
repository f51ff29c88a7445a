// Subsonic flow past a sphere (physics-reference §7.4) on Gmsh tetrahedral grids (committed under
// tests/data/flow/, made from sphere.geo): surface Cp against incompressible potential flow,
// Cp = 1 - 9/4 sin^2(theta), away from the wake, and the drag coefficient, which must be small
// and fall with grid refinement.
//
// The wall pressure is the one the scheme applies: the slip-wall face flux is [0, p_w S, 0], so
// p_w = F_momentum . S / |S|^2 per wall face (no extrapolation of a limited gradient).
#include <gtest/gtest.h>

#include <algorithm>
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
constexpr double kMach = 0.3, kGamma = 1.4;
constexpr double kWakeDeg = 120.0;  ///< Cp is compared on theta <= 120 deg (front stagnation = 0)
constexpr int kMaxIter = 800;       ///< bounds the test's cost (the residual plateaus near 1e-2)

struct SphereResult {
  int cells = 0, wall_faces = 0, iterations = 0;
  double residual_drop = 0, cp_err_max = 0, cp_err_mean = 0, cp_stag = 0, cd = 0, seconds = 0;
  std::vector<std::pair<double, double>> theta_cp;  // degrees, Cp
};

SphereResult run_sphere(const std::string& file, int max_iter, double target_drop) {
  const auto t0 = std::chrono::steady_clock::now();
  const mesh::TetMesh m = mesh::read_msh(file);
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
  // Barth-Jespersen: with Venkatakrishnan K = 5 (eps^2 = (K h)^3 ~ 100 in the 1.2-sized far-field
  // cells) the limiter is off and the start blows up; with K = 1 the residual stalls at ~1e-1.
  sch.limiter = flow::Limiter::barth_jespersen;
  flow::EulerSolver s(m, sch, bcs);
  s.set_primitive([&](const double*, double* w) {
    w[0] = 1.0;
    w[1] = kMach;
    w[2] = w[3] = 0.0;
    w[4] = 1.0 / kGamma;
  });
  flow::TimeOptions to;
  to.integrator = flow::Integrator::ssp_rk3;
  to.local_time_step = true;
  to.cfl = 0.8;
  SphereResult r;
  r.cells = m.n_cells();
  double res0 = 0;
  for (int it = 0; it < max_iter; ++it) {
    const auto info = s.step(to);
    res0 = std::max(res0, info.density_residual);
    r.residual_drop = info.density_residual / res0;
    r.iterations = it + 1;
    if (std::getenv("EVTOL_SPHERE_VERBOSE") && it % 100 == 0)
      std::printf("  it %5d  drop %.3e\n", it, r.residual_drop);
    if (r.residual_drop < target_drop) break;
  }
  std::vector<double> R(5 * static_cast<std::size_t>(m.n_cells()));
  s.residual(s.q().data(), R.data());  // refreshes the face fluxes
  const auto& F = s.face_fluxes();
  const double pinf = 1.0 / kGamma, qinf = 0.5 * 1.0 * kMach * kMach;
  double fx = 0, n = 0, nstag = 0;
  const int b0 = m.boundary_tag_begin[static_cast<std::size_t>(wall)];
  const int b1 = m.boundary_tag_begin[static_cast<std::size_t>(wall) + 1];
  r.wall_faces = b1 - b0;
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
    r.theta_cp.emplace_back(deg, cp);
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
  r.cd = fx / (qinf * std::numbers::pi * 0.25);  // reference area pi d^2 / 4, d = 1
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}
}  // namespace

// KNOWN FAILURE, reported by ctest as "Disabled" (not silently skipped): the subsonic sphere does
// not reach a steady state on these grids (residual stalls near 1e-2, rear Cp above the free-
// stream total pressure, C_D not falling with refinement) — see docs/flow-solver.md. Issue 5 stays
// open until this passes; run it by hand with --gtest_also_run_disabled_tests.
TEST(EulerSphere, DISABLED_CpAgainstPotentialFlowAndDragFalls) {
  const std::string dir = std::string(EVTOL_TEST_DATA_DIR) + "/flow/";
  const SphereResult c = run_sphere(dir + "sphere_h0.12.msh", kMaxIter, 1e-3);
  const SphereResult f = run_sphere(dir + "sphere_h0.08.msh", kMaxIter, 1e-3);
  std::printf(
      "sphere M = 0.3, MUSCL + Barth-Jespersen, local-dt SSP-RK3 (CFL 0.8), wall Cp from the wall "
      "flux\n");
  std::printf("%8s %6s %6s %10s %9s %14s %14s %9s %7s\n", "cells", "wallf", "iters", "res.drop",
              "Cp(0-10)", "mean|dCp|<120", "max|dCp|<120", "C_D", "time_s");
  for (const auto* r : {&c, &f})
    std::printf("%8d %6d %6d %10.2e %9.4f %14.4f %14.4f %9.4f %7.1f\n", r->cells, r->wall_faces,
                r->iterations, r->residual_drop, r->cp_stag, r->cp_err_mean, r->cp_err_max, r->cd,
                r->seconds);
  if (const char* out = std::getenv("EVTOL_SPHERE_CP_OUT")) {
    FILE* fp = std::fopen(out, "w");
    if (fp) {
      for (auto [t, cp] : f.theta_cp) std::fprintf(fp, "%.4f %.5f\n", t, cp);
      std::fclose(fp);
    }
  }
  EXPECT_LT(f.residual_drop, 1e-3);
  EXPECT_NEAR(f.cp_stag, 1.0227, 0.1);
  EXPECT_LT(f.cp_err_mean, 0.08);
  EXPECT_LT(f.cp_err_max, 0.35);
  EXPECT_LT(std::abs(f.cd), std::abs(c.cd));
  EXPECT_LT(std::abs(f.cd), 0.1);
}
