// Closed box with slip walls: total mass and energy are conserved to rounding while a pressure
// pulse bounces around (the flux of every interior face enters its two cells with opposite signs,
// and the mirror-state Roe flux at a wall carries no mass or energy).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "evtol/flow/solver.hpp"

using namespace evtol;

namespace {
void run(flow::Integrator integ, int steps, double& dm, double& de, double& dmax_rho, double inner_drop = 1e-3) {
  mesh::BoxSpec box;
  box.n[0] = box.n[1] = box.n[2] = 7;
  box.perturb = 0.15;
  box.seed = 3;
  const mesh::TetMesh m = mesh::build_tet_mesh(mesh::make_box_tets(box), "closed box");
  flow::BoundaryCondition wall;
  wall.type = flow::BcType::slip_wall;
  flow::EulerSolver s(m, flow::SchemeOptions{}, std::vector<flow::BoundaryCondition>(m.boundary_names.size(), wall));
  s.set_primitive([](const double* x, double* w) {
    const double r2 = (x[0] - 0.4) * (x[0] - 0.4) + (x[1] - 0.5) * (x[1] - 0.5) + (x[2] - 0.6) * (x[2] - 0.6);
    const double b = std::exp(-30.0 * r2);
    w[0] = 1.0 + 0.5 * b;
    w[1] = 0.2 * (x[1] - 0.5);
    w[2] = -0.2 * (x[0] - 0.5);
    w[3] = 0.1;
    w[4] = 1.0 + 2.0 * b;
  });
  const flow::Totals t0 = s.totals();
  flow::TimeOptions to;
  to.integrator = integ;
  to.cfl = 1.0;
  to.inner_drop = inner_drop;
  to.inner_max = 400;
  const auto q0 = s.q();
  for (int i = 0; i < steps; ++i) s.step(to);
  const flow::Totals t1 = s.totals();
  dm = std::abs(t1.mass - t0.mass) / t0.mass;
  de = std::abs(t1.energy - t0.energy) / t0.energy;
  dmax_rho = 0;
  for (int c = 0; c < m.n_cells(); ++c) dmax_rho = std::max(dmax_rho, std::abs(s.q()[5 * c] - q0[5 * c]));
}
}  // namespace

TEST(EulerConservation, ClosedBoxMassAndEnergy) {
  double dm, de, dr;
  run(flow::Integrator::ssp_rk3, 60, dm, de, dr);
  std::printf("closed box, RK3 60 steps: |dM|/M = %.3e, |dE|/E = %.3e (max local |d rho| = %.3f)\n", dm, de, dr);
  EXPECT_LT(dm, 1e-13);
  EXPECT_LT(de, 1e-13);
  EXPECT_GT(dr, 0.05);  // the flow did change
  // The rational RK update is nonlinear per cell, so dual time stepping conserves only up to the
  // inner-iteration tolerance (at convergence R*(q) = 0 is the conservative Crank-Nicolson scheme).
  double dm3, de3, dm9, de9;
  run(flow::Integrator::crank_nicolson_rrk, 3, dm3, de3, dr, 1e-3);
  run(flow::Integrator::crank_nicolson_rrk, 3, dm9, de9, dr, 1e-9);
  std::printf("closed box, CN+RRK 3 steps: inner drop 1e-3: |dM|/M = %.3e, |dE|/E = %.3e; drop 1e-9: %.3e, %.3e\n",
              dm3, de3, dm9, de9);
  EXPECT_LT(dm9, 1e-11);
  EXPECT_LT(de9, 1e-11);
  EXPECT_LT(dm9, 1e-3 * dm3);
  EXPECT_GT(dr, 0.01);
}
