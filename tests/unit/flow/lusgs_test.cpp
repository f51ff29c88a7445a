// Crank-Nicolson with the LU-SGS inner solver (docs/flow-solver.md): it solves the same implicit
// step as CN + RRK (R*(q) = 0), so both, converged tightly, give the same state; its colouring
// is valid; and its bits do not depend on the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "evtol/flow/integrators.hpp"
#include "evtol/flow/solver.hpp"
#include "evtol/flow/source.hpp"
#include "unit/flow/box_grid.hpp"

using namespace evtol;
using namespace evtol::flow;

namespace {
mesh::TetMesh pulse_box() { return test::unit_box(6, 0.15, 5, "lusgs box"); }

/// A pressure pulse with swirl in a box with slip walls on x and far field elsewhere, `steps`
/// CN steps of `cfl` times the explicit step with the given inner solver and tolerance.
std::vector<double> run(const mesh::TetMesh& m, InnerSolver inner, double drop, int max_it,
                        int steps, double cfl, double* mean_it = nullptr,
                        bool require_converged = true, Limiter limiter = Limiter::none,
                        int freeze_at = -1, double* worst_drop = nullptr, double v_inf = 0.1,
                        bool freeze_limiter = false, int krylov = 0,
                        double venkat_range = SchemeOptions{}.venkat_range,
                        KrylovPreconditioner pc = KrylovPreconditioner::rusanov,
                        double* mean_krylov = nullptr) {
  std::vector<BoundaryCondition> bcs(m.boundary_names.size());
  for (std::size_t i = 0; i < bcs.size(); ++i) {
    if (m.boundary_names[i] == "xmin" || m.boundary_names[i] == "xmax") {
      bcs[i].type = BcType::slip_wall;
    } else {
      bcs[i].type = BcType::farfield;
      bcs[i].rho = 1.0;
      bcs[i].vel[1] = v_inf;
      bcs[i].p = 1.0 / 1.4;
    }
  }
  SchemeOptions sch;
  sch.limiter = limiter;  // none: smooth flow; a live limiter's switching stalls tight convergence
  sch.venkat_range = venkat_range;
  EulerSolver s(m, sch, bcs);
  s.set_primitive([](const double* x, double* w) {
    const double r2 =
        (x[0] - 0.4) * (x[0] - 0.4) + (x[1] - 0.5) * (x[1] - 0.5) + (x[2] - 0.6) * (x[2] - 0.6);
    const double b = std::exp(-30.0 * r2);
    w[0] = 1.0 + 0.2 * b;
    w[1] = 0.2 * (x[1] - 0.5);
    w[2] = 0.1 - 0.2 * (x[0] - 0.5);
    w[3] = 0.05;
    w[4] = 1.0 / 1.4 + 0.3 * b;
  });
  TimeOptions to;
  to.integrator = Integrator::crank_nicolson_rrk;
  to.inner_solver = inner;
  to.cfl = cfl;
  to.inner_drop = drop;
  to.inner_max = max_it;
  to.freeze_switches_at = freeze_at;
  to.freeze_limiter = freeze_limiter;
  to.krylov_dim = krylov;
  to.krylov_preconditioner = pc;
  double its = 0, kits = 0;
  if (worst_drop) *worst_drop = 0;
  for (int i = 0; i < steps; ++i) {
    const StepInfo in = s.step(to);
    if (require_converged) {
      EXPECT_LT(in.residual_drop, drop) << "step " << i << " did not converge";
    }
    its += in.inner_iterations;
    kits += in.krylov_iterations;
    if (worst_drop) *worst_drop = std::max(*worst_drop, in.residual_drop);
  }
  EXPECT_EQ(s.switch_mode(), SwitchMode::live);  // the step leaves the switches live
  EXPECT_EQ(s.limiter_mode(), SwitchMode::live);
  if (mean_it) *mean_it = its / steps;
  if (mean_krylov) *mean_krylov = kits / steps;
  return s.q();
}
}  // namespace

TEST(CrankNicolsonLuSgs, MatchesConvergedRrk) {
  const mesh::TetMesh m = pulse_box();
  double it_rrk = 0, it_lu = 0;
  const auto q_rrk = run(m, InnerSolver::rrk, 1e-10, 4000, 2, 4.0, &it_rrk);
  const auto q_lu = run(m, InnerSolver::lu_sgs, 1e-10, 400, 2, 4.0, &it_lu);
  double d = 0, dq = 0;
  const auto q0 = run(m, InnerSolver::lu_sgs, 1e-10, 400, 0, 4.0);
  for (std::size_t i = 0; i < q_rrk.size(); ++i) {
    d = std::max(d, std::abs(q_rrk[i] - q_lu[i]));
    dq = std::max(dq, std::abs(q_rrk[i] - q0[i]));
  }
  std::printf(
      "CN at 4x the explicit step, inner drop 1e-10: RRK %.1f, LU-SGS %.1f iterations per step; "
      "max |q_rrk - q_lusgs| = %.2e (change over the steps %.2e)\n",
      it_rrk, it_lu, d, dq);
  EXPECT_GT(dq, 1e-3);  // the flow did change
  EXPECT_LT(d, 1e-8);
  EXPECT_LT(it_lu, it_rrk);
}

TEST(CrankNicolsonLuSgs, ColouringSeparatesNeighbours) {
  const mesh::TetMesh m = pulse_box();
  EulerSolver s(m, SchemeOptions{},
                std::vector<BoundaryCondition>(m.boundary_names.size(), BoundaryCondition{}));
  s.set_primitive([](const double*, double* w) {
    w[0] = 1.225;
    w[1] = w[2] = w[3] = 0.0;
    w[4] = 101325.0;
  });
  CrankNicolsonLuSgsIntegrator lu;
  TimeOptions to;
  to.integrator = Integrator::crank_nicolson_rrk;
  to.inner_solver = InnerSolver::lu_sgs;
  to.inner_max = 2;
  s.step(to);  // sets q^n for the private integrator below
  (void)lu.step(s, to);
  const std::vector<std::int32_t>& col = lu.colouring();
  ASSERT_EQ(col.size(), static_cast<std::size_t>(m.n_cells()));
  ASSERT_GE(lu.colours(), 2);
  EXPECT_LE(lu.colours(), 5);
  for (int c = 0; c < m.n_cells(); ++c)
    for (int k = 0; k < 4; ++k) {
      const std::int32_t nb = m.cell_nbr[4 * static_cast<std::size_t>(c) + k];
      if (nb >= 0) {
        EXPECT_NE(col[static_cast<std::size_t>(c)], col[static_cast<std::size_t>(nb)]);
      }
    }
}

TEST(CrankNicolsonLuSgs, BitwiseIdenticalForOneAndTwoThreads) {
  const mesh::TetMesh m = pulse_box();
  const int saved = num_threads();
  set_num_threads(1);
  const auto q1 = run(m, InnerSolver::lu_sgs, 1e-3, 30, 2, 10.0, nullptr, false);
  set_num_threads(2);
  const auto q2 = run(m, InnerSolver::lu_sgs, 1e-3, 30, 2, 10.0, nullptr, false);
  set_num_threads(saved);
  ASSERT_EQ(q1.size(), q2.size());
  for (std::size_t i = 0; i < q1.size(); ++i) ASSERT_EQ(q1[i], q2[i]) << "entry " << i;
}

// With the Venkatakrishnan limiter and far-field faces where the normal speed changes sign (the
// free stream's 0.05 against the pulse's 0.05 through the z faces), the live switches (limiter
// values, the far field's inflow/outflow branch) change between the iterates and LU-SGS stalls,
// as on the actuator-disk grids; with them frozen after five iterates the same steps converge to
// 1e-8, and freezing later changes the state by little against the steps' change
// (docs/actuator-disk.md "Inner solver"). The limiter here is the threshold alone
// (venkat_range = 0, the default): with the range cap 0.5 (docs/flow-solver.md) the live switches
// of this case converge too (37 iterations per step, worst drop 7.9e-9, measured 2026-12-25), so
// the stall this test needs is that of the limiter before the cap.
TEST(CrankNicolsonLuSgs, FrozenSwitchesConvergeWhereLiveOnesStall) {
  const mesh::TetMesh m = pulse_box();
  const Limiter venkat = Limiter::venkatakrishnan;
  double it_live = 0, it5 = 0, it10 = 0, worst_live = 0, worst5 = 0, worst10 = 0;
  (void)run(m, InnerSolver::lu_sgs, 1e-8, 120, 3, 8.0, &it_live, false, venkat, -1, &worst_live,
            0.05, false, 0, 0.0);
  const auto q5 = run(m, InnerSolver::lu_sgs, 1e-8, 120, 3, 8.0, &it5, true, venkat, 5, &worst5,
                      0.05, false, 0, 0.0);
  const auto q10 = run(m, InnerSolver::lu_sgs, 1e-8, 120, 3, 8.0, &it10, true, venkat, 10, &worst10,
                       0.05, false, 0, 0.0);
  const auto q0 = run(m, InnerSolver::lu_sgs, 1e-8, 120, 0, 8.0, nullptr, true, venkat, -1, nullptr,
                      0.05, false, 0, 0.0);
  double d = 0, dq = 0, d2 = 0, dq2 = 0;  // max and sum of squares over the entries
  for (std::size_t i = 0; i < q5.size(); ++i) {
    d = std::max(d, std::abs(q5[i] - q10[i]));
    dq = std::max(dq, std::abs(q5[i] - q0[i]));
    d2 += (q5[i] - q10[i]) * (q5[i] - q10[i]);
    dq2 += (q5[i] - q0[i]) * (q5[i] - q0[i]);
  }
  std::printf(
      "CN at 8x the explicit step, Venkatakrishnan, inner drop 1e-8, 3 steps: live switches %.1f "
      "iterations per step, worst drop %.2e; frozen at iterate 5: %.1f, worst %.2e; at 10: %.1f, "
      "worst %.2e; |q_5 - q_10| max %.2e, L2 %.2e (change over the steps: max %.2e, L2 %.2e)\n",
      it_live, worst_live, it5, worst5, it10, worst10, d, std::sqrt(d2), dq, std::sqrt(dq2));
  EXPECT_GT(worst_live, 1e-3);  // the stall that freezing removes
  EXPECT_LT(worst5, 1e-8);
  EXPECT_LT(worst10, 1e-8);
  EXPECT_GT(dq, 1e-3);  // the flow did change
  // and the frozen steps are nearly the same steps (the branch kept at a face where the normal
  // speed changes sign differs between the two: the largest differences sit there)
  EXPECT_LT(d2, 1e-4 * dq2);
  EXPECT_LT(d, 3e-2 * dq);
}

// Jacobian-free Newton-Krylov inner iterations (GMRES preconditioned by the LU-SGS sweeps) solve
// the same CN step: converged tightly they give the plain LU-SGS state, in fewer (outer)
// iterations. The far-field branches are frozen from iterate 1: with them live the Newton steps
// flip a branch back and forth and the iteration cycles (measured: |R*| 1.21, 1.32, 1.21, ...).
TEST(CrankNicolsonLuSgs, NewtonKrylovMatchesConvergedLuSgs) {
  const mesh::TetMesh m = pulse_box();
  double it_lu = 0, it_nk = 0;
  const auto q_lu = run(m, InnerSolver::lu_sgs, 1e-10, 400, 2, 4.0, &it_lu);
  const auto q_nk = run(m, InnerSolver::lu_sgs, 1e-10, 60, 2, 4.0, &it_nk, true, Limiter::none, 1,
                        nullptr, 0.1, false, 10);
  const auto q0 = run(m, InnerSolver::lu_sgs, 1e-10, 400, 0, 4.0);
  double d = 0, dq = 0;
  for (std::size_t i = 0; i < q_lu.size(); ++i) {
    d = std::max(d, std::abs(q_lu[i] - q_nk[i]));
    dq = std::max(dq, std::abs(q_lu[i] - q0[i]));
  }
  std::printf(
      "CN at 4x the explicit step, inner drop 1e-10: LU-SGS %.1f sweeps, Newton-Krylov (10) %.1f "
      "Newton steps per step; max |q_lusgs - q_nk| = %.2e (change over the steps %.2e)\n",
      it_lu, it_nk, d, dq);
  EXPECT_GT(dq, 1e-3);
  EXPECT_LT(d, 1e-8);
  EXPECT_LT(it_nk, 0.5 * it_lu);
}

// The Roe preconditioner (the first-order Roe flux's own Jacobian in the sweeps, 5 x 5 blocks)
// changes only the path: converged tightly, Newton-Krylov gives the state it gives with the
// Rusanov sweeps, and in fewer GMRES iterations, the sweeps now damping the slow (convective)
// waves by their own speed |U| rather than by |U| + c. The far-field branches are frozen at q^n
// (iterate 0), the same for both: frozen at iterate 1 they are those of each solver's own first
// Newton iterate, a few faces differ, and so does the discrete problem (measured: 1.6e-2).
TEST(CrankNicolsonLuSgs, RoePreconditionerSameStateFewerKrylovIterations) {
  const mesh::TetMesh m = pulse_box();
  double k_rus = 0, k_roe = 0;
  const auto q_rus = run(m, InnerSolver::lu_sgs, 1e-10, 60, 2, 20.0, nullptr, true, Limiter::none,
                         0, nullptr, 0.1, false, 10, SchemeOptions{}.venkat_range,
                         KrylovPreconditioner::rusanov, &k_rus);
  const auto q_roe = run(m, InnerSolver::lu_sgs, 1e-10, 60, 2, 20.0, nullptr, true, Limiter::none,
                         0, nullptr, 0.1, false, 10, SchemeOptions{}.venkat_range,
                         KrylovPreconditioner::roe, &k_roe);
  double d = 0;
  for (std::size_t i = 0; i < q_rus.size(); ++i) d = std::max(d, std::abs(q_rus[i] - q_roe[i]));
  std::printf(
      "CN at 20x the explicit step, inner drop 1e-10: GMRES iterations per step, Rusanov sweeps "
      "%.1f, Roe sweeps %.1f; max |q_rusanov - q_roe| = %.2e\n",
      k_rus, k_roe, d);
  EXPECT_LT(d, 1e-8);
  EXPECT_LT(k_roe, 0.8 * k_rus);
}

// Newton-Krylov's scalar products run in parallel over fixed blocks and add the blocks' sums in
// block order, so its iterates, like the sweeps', do not depend on the thread count (with either
// preconditioner: the Roe blocks are built per cell).
TEST(CrankNicolsonLuSgs, NewtonKrylovBitwiseIdenticalForOneAndTwoThreads) {
  const mesh::TetMesh m = pulse_box();
  const int saved = num_threads();
  for (const KrylovPreconditioner pc : {KrylovPreconditioner::rusanov, KrylovPreconditioner::roe}) {
    set_num_threads(1);
    const auto q1 = run(m, InnerSolver::lu_sgs, 1e-6, 30, 2, 4.0, nullptr, true, Limiter::none, 1,
                        nullptr, 0.1, false, 10, SchemeOptions{}.venkat_range, pc);
    set_num_threads(2);
    const auto q2 = run(m, InnerSolver::lu_sgs, 1e-6, 30, 2, 4.0, nullptr, true, Limiter::none, 1,
                        nullptr, 0.1, false, 10, SchemeOptions{}.venkat_range, pc);
    set_num_threads(saved);
    ASSERT_EQ(q1.size(), q2.size());
    for (std::size_t i = 0; i < q1.size(); ++i)
      ASSERT_EQ(q1[i], q2[i]) << "entry " << i << (pc == KrylovPreconditioner::roe ? " (roe)" : "");
  }
}

// An impulsive start: still air (a steady state of the residual) and, from this step on, a
// momentum source (an actuator disk switched on). R*(q^n) = R(q^n) - S has no density part, so a
// drop measured from it alone reads 1e11 and more and never meets the criterion; measured from
// the larger of the first two iterates' residuals (the first update's is the step's scale) the
// step converges like any other.
TEST(CrankNicolsonLuSgs, ImpulsiveSourceStartMeetsTheCriterion) {
  const mesh::TetMesh m = pulse_box();
  std::vector<BoundaryCondition> bcs(m.boundary_names.size());
  for (auto& b : bcs) {  // still air at sea level, SI (the rounding of p = 1e5 Pa in R_rho)
    b.type = BcType::farfield;
    b.rho = 1.225;
    b.p = 101325.0;
  }
  SchemeOptions sch;
  sch.limiter = Limiter::none;  // smooth: no switch of the limiter's in the way of 1e-4
  EulerSolver s(m, sch, bcs);
  s.set_primitive([](const double*, double* w) {
    w[0] = 1.225;
    w[1] = w[2] = w[3] = 0.0;
    w[4] = 101325.0;
  });
  // a z force of up to 500 N/m^3 near the box's centre (cell-integrated: f V), its work f.u
  struct Push final : CellSource {
    const mesh::TetMesh* m = nullptr;
    void subtract_from_residual(const double* w, double* R) const override {
      for (int c = 0; c < m->n_cells(); ++c) {
        const double* x = &m->cell_centroid[3 * static_cast<std::size_t>(c)];
        const double r2 =
            (x[0] - 0.5) * (x[0] - 0.5) + (x[1] - 0.5) * (x[1] - 0.5) + (x[2] - 0.5) * (x[2] - 0.5);
        const double f = 500.0 * std::exp(-20.0 * r2) * m->cell_volume[static_cast<std::size_t>(c)];
        R[StateLayout::at(c, 3)] -= f;
        R[StateLayout::at(c, 4)] -= f * w[StateLayout::at(c, 3)];
      }
    }
  } push;
  push.m = &m;
  s.set_source(&push);
  TimeOptions to;
  to.integrator = Integrator::crank_nicolson_rrk;
  to.inner_solver = InnerSolver::lu_sgs;
  to.cfl = 4.0;
  to.inner_drop = 1e-4;
  to.inner_max = 200;
  to.freeze_switches_at = 1;  // still air at the far field: u.n ~ 0, the branch flips otherwise
  for (int i = 0; i < 2; ++i) {
    const StepInfo in = s.step(to);
    EXPECT_LT(in.residual_drop, 1e-4) << "step " << i;
    EXPECT_LT(in.inner_iterations, 200) << "step " << i;
  }
  // the source did push the air up
  double pz = 0;
  for (int c = 0; c < m.n_cells(); ++c) pz += s.q()[StateLayout::at(c, 3)];
  EXPECT_GT(pz, 0.0);
}
