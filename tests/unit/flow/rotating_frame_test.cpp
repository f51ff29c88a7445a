// The steady rotating frame (evtol/flow/rotating_frame.hpp): the free-stream / GCL property of
// its face speeds (still air and an axial stream stay uniform at rounding, with walls and far
// fields turning with the frame) and the sign and size of the momentum source.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "evtol/flow/rotating_frame.hpp"
#include "evtol/flow/solver.hpp"
#include "evtol/mesh/tet_mesh.hpp"

using namespace evtol;
using namespace evtol::flow;

namespace {

mesh::TetMesh box(int n) {
  mesh::BoxSpec b;
  for (int d = 0; d < 3; ++d) {
    b.lo[d] = -1.0;
    b.hi[d] = 1.0;
    b.n[d] = n;
  }
  b.perturb = 0.25;  // irregular cells: the GCL must not rely on symmetry
  b.seed = 7;
  return mesh::build_tet_mesh(mesh::make_box_tets(b), "rotating box");
}

/// Still air or an axial stream through a frame turning at 150 rad/s (about a point off the
/// centre); for still air the box's top and bottom are slip walls turning with the frame, the
/// rest far field (a wall across the rotation would push the air).
double max_drift(const mesh::TetMesh& m, double w_axial, int steps,
                 BcType far = BcType::farfield) {
  const double rho = 1.2, p = 101325.0;
  std::vector<BoundaryCondition> bcs(m.boundary_names.size());
  // slip walls on the boundaries normal to the axis (the rotation slides along them, V_g = 0)
  std::vector<bool> axial_normal(bcs.size(), true);
  for (std::int32_t b = 0; b < m.n_boundary_faces(); ++b) {
    const double* S = &m.face_area[3 * static_cast<std::size_t>(m.n_interior_faces + b)];
    if (std::abs(S[0]) + std::abs(S[1]) > 1e-12 * std::abs(S[2]))
      axial_normal[static_cast<std::size_t>(m.boundary_face_tag[b])] = false;
  }
  for (std::size_t t = 0; t < bcs.size(); ++t) {
    bcs[t].type = axial_normal[t] ? BcType::slip_wall : far;
    bcs[t].rho = rho;
    bcs[t].vel[2] = w_axial;
    bcs[t].p = p;
  }
  if (w_axial != 0.0)
    for (auto& b : bcs) b.type = far;  // a wall would stop the stream
  EulerSolver s(m, SchemeOptions{}, bcs);
  s.set_primitive([&](const double*, double* w) {
    w[0] = rho;
    w[1] = w[2] = 0.0;
    w[3] = w_axial;
    w[4] = p;
  });
  const std::vector<double> q0 = s.q();
  RotatingFrame frame({0.0, 0.0, 150.0}, {0.1, -0.2, 0.3});
  frame.attach(s);
  TimeOptions t;
  t.integrator = Integrator::ssp_rk3;
  t.cfl = 1.0;
  t.local_time_step = true;
  for (int i = 0; i < steps; ++i) s.step(t);
  double drift = 0.0;
  for (std::size_t i = 0; i < q0.size(); ++i) {
    const double scale = (i % 5 == 4) ? q0[i] : rho * 340.0;  // energy, else momentum scale
    drift = std::max(drift, std::abs(s.q()[i] - q0[i]) / scale);
  }
  return drift;
}

}  // namespace

TEST(RotatingFrame, FaceSpeedsCloseEveryCell) {
  const mesh::TetMesh m = box(4);
  std::vector<BoundaryCondition> bcs(m.boundary_names.size());
  for (auto& b : bcs) b.type = BcType::farfield;
  EulerSolver s(m, SchemeOptions{}, bcs);
  RotatingFrame frame({3.0, -40.0, 150.0}, {0.1, -0.2, 0.3});
  frame.attach(s);
  // sum_f V_g |S_f| over each cell: the discrete GCL of a rigid rotation
  std::vector<double> sum(static_cast<std::size_t>(m.n_cells()), 0.0);
  const auto& vg = s.geometry().face_grid_speed();
  for (std::int32_t f = 0; f < m.n_faces(); ++f) {
    const double* S = &m.face_area[3 * static_cast<std::size_t>(f)];
    const double a = std::sqrt(S[0] * S[0] + S[1] * S[1] + S[2] * S[2]);
    sum[static_cast<std::size_t>(m.face_owner[f])] += vg[f] * a;
    if (f < m.n_interior_faces) sum[static_cast<std::size_t>(m.face_neighbour[f])] -= vg[f] * a;
  }
  double worst = 0.0;
  for (double x : sum) worst = std::max(worst, std::abs(x));
  // |V_g| reaches ~250 m/s on faces of ~0.1 m^2
  EXPECT_LT(worst, 1e-12 * 250.0);
  EXPECT_GT(*std::max_element(vg.begin(), vg.end()), 10.0);  // the faces do move
}

TEST(RotatingFrame, StillAirStaysAtRounding) {
  // 30 local-time steps with walls and far fields moving at up to ~250 m/s relative to the grid
  EXPECT_LT(max_drift(box(5), 0.0, 30), 1e-11);
  // the hover far field (static pressure out, total pressure in) keeps it too
  EXPECT_LT(max_drift(box(5), 0.0, 30, BcType::pressure_farfield), 1e-11);
}

TEST(RotatingFrame, AxialStreamStaysAtRounding) {
  // a uniform stream along Omega is steady in the rotating frame too (Omega x rho u = 0)
  EXPECT_LT(max_drift(box(5), 20.0, 30), 1e-11);
  EXPECT_LT(max_drift(box(5), 20.0, 30, BcType::pressure_farfield), 1e-11);
}

TEST(RotatingFrame, SourceTurnsTheAbsoluteVelocityBackwards) {
  // A uniform stream u = (U, 0, 0) seen from axes turning at omega about +z turns at -omega:
  // d(rho v)/dt = -(Omega x rho u)_y = -omega rho U in every cell (the fluxes of a uniform state
  // cancel by the GCL).
  const mesh::TetMesh m = box(4);
  const double rho = 1.1, U = 30.0, w = 12.0, p = 9.0e4;
  std::vector<BoundaryCondition> bcs(m.boundary_names.size());
  for (auto& b : bcs) {
    b.type = BcType::farfield;
    b.rho = rho;
    b.vel[0] = U;
    b.p = p;
  }
  EulerSolver s(m, SchemeOptions{}, bcs);
  s.set_primitive([&](const double*, double* wp) {
    wp[0] = rho;
    wp[1] = U;
    wp[2] = wp[3] = 0.0;
    wp[4] = p;
  });
  RotatingFrame frame({0.0, 0.0, w}, {0.0, 0.0, 0.0});
  frame.attach(s);
  std::vector<double> R(s.q().size());
  s.residual(s.q().data(), R.data());
  for (int c = 0; c < m.n_cells(); ++c) {
    const double V = m.cell_volume[static_cast<std::size_t>(c)];
    const double* Rc = &R[StateLayout::at(c, 0)];
    EXPECT_NEAR(-Rc[2] / V, -w * rho * U, 1e-8 * w * rho * U) << "cell " << c;
    EXPECT_NEAR(Rc[1] / V, 0.0, 1e-8 * w * rho * U);
    EXPECT_NEAR(Rc[0] / V, 0.0, 1e-9 * rho * U);
  }
}

TEST(RotatingFrame, RefusesAGridThatAlreadyMoves) {
  const mesh::TetMesh m = box(2);
  std::vector<BoundaryCondition> bcs(m.boundary_names.size());
  for (auto& b : bcs) b.type = BcType::farfield;
  EulerSolver s(m, SchemeOptions{}, bcs);
  struct Still final : GridMotion {
    void place(double, double, FlowGeometry&) override {}
  } still;
  s.set_motion(&still);
  RotatingFrame frame({0.0, 0.0, 1.0}, {0.0, 0.0, 0.0});
  EXPECT_THROW(frame.attach(s), std::logic_error);
}

namespace {

/// A columnar vortex about the rotation axis, u_theta = V0 (r/rc) exp((1 - r^2/rc^2)/2) with the
/// radial equilibrium p = p_inf - rho V0^2 e exp(-r^2/rc^2) / 2 (constant density): a steady
/// Euler solution, axisymmetric, so steady in a frame turning about its axis too (absolute
/// velocity formulation: flux relative to the turning faces plus the source -Omega x rho u).
/// Returns the discrete steady residual of the exact state, RMS over the cells inside r < 3 rc
/// of |R_momentum| / V over rho V0^2 / rc (the truncation error of the steady operator), with
/// the frame turning at omega (0: fixed grid).
double vortex_truncation(double omega) {
  mesh::BoxSpec b;
  for (int d = 0; d < 3; ++d) {
    b.lo[d] = -1.0;
    b.hi[d] = 1.0;
    b.n[d] = 10;
  }
  b.perturb = 0.25;
  b.seed = 7;
  const mesh::TetMesh m = mesh::build_tet_mesh(mesh::make_box_tets(b), "vortex box");
  const double rho = 1.2, p_inf = 101325.0, V0 = 30.0, rc = 0.25;
  std::vector<BoundaryCondition> bcs(m.boundary_names.size());
  for (std::size_t t = 0; t < bcs.size(); ++t) {
    // slip walls normal to the axis (the rotation slides along them), far field on the sides
    const bool ends = m.boundary_names[t] == "zmin" || m.boundary_names[t] == "zmax";
    bcs[t].type = ends ? BcType::slip_wall : BcType::farfield;
    bcs[t].rho = rho;
    bcs[t].p = p_inf;
  }
  EulerSolver s(m, SchemeOptions{}, bcs);
  s.set_primitive([&](const double* x, double* w) {
    const double r2 = (x[0] * x[0] + x[1] * x[1]) / (rc * rc);
    const double k = V0 / rc * std::exp(0.5 * (1.0 - r2));  // u_theta / r
    w[0] = rho;
    w[1] = -k * x[1];
    w[2] = k * x[0];
    w[3] = 0.0;
    w[4] = p_inf - 0.5 * rho * V0 * V0 * std::exp(1.0 - r2);
  });
  RotatingFrame frame({0.0, 0.0, omega}, {0.0, 0.0, 0.0});
  if (omega != 0.0) frame.attach(s);
  std::vector<double> R(s.q().size());
  s.residual(s.q().data(), R.data());
  double sum = 0.0;
  int n = 0;
  for (int c = 0; c < m.n_cells(); ++c) {
    const double* x = &m.cell_centroid[3 * static_cast<std::size_t>(c)];
    if (std::hypot(x[0], x[1]) > 3.0 * rc) continue;
    const double V = m.cell_volume[static_cast<std::size_t>(c)];
    for (int k = 1; k <= 3; ++k) sum += std::pow(R[StateLayout::at(c, k)] / V, 2);
    ++n;
  }
  return std::sqrt(sum / n) / (rho * V0 * V0 / rc);
}

}  // namespace

TEST(RotatingFrame, AxisymmetricVortexIsAsSteadyAsOnAFixedGrid) {
  // A non-uniform steady state: the source must balance the flux of the turning faces. At
  // 300 rad/s the box's corners move at 424 m/s (M 1.25; the rotor grid's far field: M 1.76),
  // the vortex core (r = rc) at 75 m/s against its own 30 m/s; a source inconsistent with the
  // flux (wrong sign, relative instead of absolute velocity) leaves a residual of order
  // rho Omega V0 ~ rho V0^2 / rc * 2.5 instead of the scheme's truncation error.
  const double fixed = vortex_truncation(0.0), turning = vortex_truncation(300.0);
  std::printf("vortex: steady residual %.4g (fixed grid), %.4g (turning at 300 rad/s)\n", fixed,
              turning);
  EXPECT_LT(turning, 2.0 * fixed);
  EXPECT_GT(fixed, 0.0);
}
