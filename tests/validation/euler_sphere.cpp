// Subsonic flow past a sphere (physics-reference §7.4) on Gmsh tetrahedral grids (committed under
// tests/data/flow/, made from sphere.geo): surface Cp against incompressible potential flow,
// Cp = 1 - 9/4 sin^2(theta), away from the wake, and the drag coefficient, which must be small
// and fall with grid refinement.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "evtol/flow/solver.hpp"
#include "evtol/mesh/msh_io.hpp"

using namespace evtol;

namespace {
struct SphereResult {
  int cells = 0, iterations = 0;
  double residual_drop = 0, cp_err_max = 0, cp_err_mean = 0, cd = 0;
  std::vector<std::pair<double, double>> theta_cp;  // degrees, Cp
};

SphereResult run_sphere(const std::string& file, int max_iter) {
  const mesh::TetMesh m = mesh::read_msh(file);
  const double M = 0.3, gamma = 1.4;
  flow::BoundaryCondition ff;
  ff.type = flow::BcType::farfield;
  ff.rho = 1.0;
  ff.vel[0] = M;
  ff.p = 1.0 / gamma;
  std::vector<flow::BoundaryCondition> bcs(m.boundary_names.size(), ff);
  const int wall = m.boundary_index("wall_sphere");
  EXPECT_GE(wall, 0);
  bcs[static_cast<std::size_t>(wall)].type = flow::BcType::slip_wall;
  flow::SchemeOptions sch;
  sch.venkat_k = 1.0;  // eps^2 = (K h)^3: K = 1 keeps the limiter active on this grid (h ~ 0.1)
  flow::EulerSolver s(m, sch, bcs);
  s.set_primitive([&](const double*, double* w) {
    w[0] = 1.0;
    w[1] = M;
    w[2] = w[3] = 0.0;
    w[4] = 1.0 / gamma;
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
    if (it == 0) res0 = info.density_residual;
    r.residual_drop = info.density_residual / res0;
    r.iterations = it + 1;
    if (r.residual_drop < 1e-3) break;
  }
  std::vector<double> R(5 * static_cast<std::size_t>(m.n_cells()));
  s.residual(s.q().data(), R.data());  // refreshes the gradients
  const auto& grad = s.gradients();
  const auto w = s.primitive();
  const double qinf = 0.5 * M * M;
  double fx = 0, n = 0;
  const int b0 = m.boundary_tag_begin[static_cast<std::size_t>(wall)], b1 = m.boundary_tag_begin[static_cast<std::size_t>(wall) + 1];
  for (int b = b0; b < b1; ++b) {
    const int f = m.n_interior_faces + b, c = m.face_owner[static_cast<std::size_t>(f)];
    const double* xf = &m.face_centroid[3 * static_cast<std::size_t>(f)];
    const double* xc = &m.cell_centroid[3 * static_cast<std::size_t>(c)];
    double p = w[5 * static_cast<std::size_t>(c) + 4];
    for (int k = 0; k < 3; ++k) p += grad[15 * static_cast<std::size_t>(c) + 12 + k] * (xf[k] - xc[k]);  // linear extrapolation
    const double cp = (p - 1.0 / gamma) / qinf;
    const double rad = std::sqrt(xf[0] * xf[0] + xf[1] * xf[1] + xf[2] * xf[2]);
    const double theta = std::acos(std::clamp(-xf[0] / rad, -1.0, 1.0));  // from the front stagnation point
    const double exact = 1.0 - 2.25 * std::sin(theta) * std::sin(theta);
    const double deg = theta * 180.0 / std::numbers::pi;
    r.theta_cp.emplace_back(deg, cp);
    if (deg <= 120.0) {
      const double e = std::abs(cp - exact);
      r.cp_err_max = std::max(r.cp_err_max, e);
      r.cp_err_mean += e;
      n += 1;
    }
    fx += (p - 1.0 / gamma) * m.face_area[3 * static_cast<std::size_t>(f)];  // pressure force on the body (area out of the fluid cell = into the body)
  }
  r.cp_err_mean /= n;
  r.cd = fx / (qinf * std::numbers::pi * 0.25);
  return r;
}
}  // namespace

TEST(EulerSphere, CpAgainstPotentialFlowAndDragFalls) {
  const std::string dir = std::string(EVTOL_TEST_DATA_DIR) + "/flow/";
  const SphereResult c = run_sphere(dir + "sphere_h0.12.msh", 700);
  const SphereResult f = run_sphere(dir + "sphere_h0.08.msh", 700);
  std::printf("sphere M = 0.3, MUSCL + Venkatakrishnan (K = 1), local-dt SSP-RK3\n");
  std::printf("%8s %6s %10s %14s %14s %10s\n", "cells", "iters", "res.drop", "mean|dCp|<120", "max|dCp|<120", "C_D");
  for (const auto* r : {&c, &f})
    std::printf("%8d %6d %10.2e %14.4f %14.4f %10.4f\n", r->cells, r->iterations, r->residual_drop, r->cp_err_mean,
                r->cp_err_max, r->cd);
  if (const char* out = std::getenv("EVTOL_SPHERE_CP_OUT")) {
    FILE* fp = std::fopen(out, "w");
    if (fp) {
      for (auto [t, cp] : f.theta_cp) std::fprintf(fp, "%.4f %.5f\n", t, cp);
      std::fclose(fp);
    }
  }
  EXPECT_LT(f.cp_err_mean, 0.08);
  EXPECT_LT(f.cp_err_max, 0.35);
  EXPECT_LT(std::abs(f.cd), std::abs(c.cd));
  EXPECT_LT(std::abs(f.cd), 0.1);
}
