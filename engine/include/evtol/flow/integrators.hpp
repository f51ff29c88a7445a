#pragma once
// Time integrators as strategies over EulerSolver::residual(). Each owns its work arrays (sized
// once), places the grid for every residual evaluation through EulerSolver::place_grid, and
// leaves the clock to EulerSolver::advance_clock. Stage configurations (docs/mcd.md):
//   explicit Euler, SSP-RK3: each stage at its own instant (t^n; t^n, t^n+dt, t^n+dt/2), with the
//     zone poses and rigid face speeds of that instant;
//   Crank-Nicolson + RRK: every residual of the step (R(q^n) and the inner R(q)) on the mid-step
//     configuration of the slab [t^n, t^n+dt] with the slab's mean face speeds, as the space-time
//     finite-volume form asks (physics-reference §2.5).
// Either way each cell's face speeds satisfy sum_f V_g,f |S_f| = 0 on the configuration used
// (rigid zones: the cell volumes never change), so a uniform state stays uniform.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "evtol/flow/solver.hpp"

namespace evtol::flow {

class TimeIntegrator {
 public:
  virtual ~TimeIntegrator() = default;
  /// One physical step of s (s.q() in place). Throws PhysicsError from the residual or the
  /// state checks; EulerSolver::step restores the state.
  virtual StepInfo step(EulerSolver& s, const TimeOptions& opt) = 0;
  [[nodiscard]] virtual std::size_t memory_bytes() const = 0;

 protected:
  static std::size_t bytes(const std::vector<double>& v) { return v.capacity() * sizeof(double); }
};

/// Work arrays shared by the one-residual-per-stage explicit schemes.
class ExplicitIntegrator : public TimeIntegrator {
 public:
  [[nodiscard]] std::size_t memory_bytes() const override {
    return bytes(R_) + bytes(lambda_) + bytes(dtc_);
  }

 protected:
  std::vector<double> R_, lambda_, dtc_;
};

/// One-stage forward Euler (the benchmark's rhoCentralFoam analogue).
class ExplicitEulerIntegrator final : public ExplicitIntegrator {
 public:
  StepInfo step(EulerSolver& s, const TimeOptions& opt) override;
};

/// Shu-Osher three-stage SSP Runge-Kutta [Shu & Osher, J. Comput. Phys. 77 (1988) 439, Eq. (2.18)].
class SspRk3Integrator final : public ExplicitIntegrator {
 public:
  StepInfo step(EulerSolver& s, const TimeOptions& opt) override;
};

/// Crank-Nicolson in physical time, each step solved in pseudo time with Wambecq's two-stage
/// rational Runge-Kutta method (physics-reference §2.5).
class CrankNicolsonRrkIntegrator final : public TimeIntegrator {
 public:
  StepInfo step(EulerSolver& s, const TimeOptions& opt) override;
  [[nodiscard]] std::size_t memory_bytes() const override {
    return bytes(R_) + bytes(Rn_) + bytes(g1_) + bytes(qt_) + bytes(lambda_) + bytes(dtc_) +
           bytes(r2_);
  }

 private:
  std::vector<double> R_, Rn_, g1_, qt_, lambda_, dtc_, r2_;  ///< r2_: per-cell squared norm
};

/// Greedy colouring in cell order: each cell takes the smallest colour none of its face
/// neighbours (mesh.cell_nbr) has yet; deterministic, at most 5 colours with 4 neighbours.
std::vector<std::int32_t> greedy_colouring(const mesh::TetMesh& mesh);

/// Crank-Nicolson in physical time, each step solved by matrix-free LU-SGS in pseudo time
/// [Jameson & Yoon, AIAA J. 25 (1987) 929; unstructured form: Sharov & Nakahashi, AIAA J. 36
/// (1998) 484]: one residual and one symmetric Gauss-Seidel sweep pair per inner iteration on
/// [V/dt + V/dtau + (1/2) dR/dq] dq = -R*, with the first-order Rusanov splitting of the flux
/// Jacobian (spectral radius r_f = max(|U - V_g| + c) |S| over the face's two cells). The
/// sweeps run over a greedy colouring of the cells (no two neighbours share a colour), colour by
/// colour, the cells of one colour in parallel: the bits do not depend on the thread count.
/// Distributed (a CellReduction): the whole grid's colouring, and the halo cells' updates from
/// their owners after every colour of both sweeps, so the bits do not depend on the rank count.
class CrankNicolsonLuSgsIntegrator final : public TimeIntegrator {
 public:
  StepInfo step(EulerSolver& s, const TimeOptions& opt) override;
  [[nodiscard]] std::size_t memory_bytes() const override {
    return bytes(R_) + bytes(Rn_) + bytes(lambda_) + bytes(dq_) + bytes(diag_) + bytes(rf_) +
           bytes(r2_) + bytes(kv_) + bytes(kz_) + bytes(kq_) + bytes(kr_) + (blocks_.capacity() + dinv_.capacity()) * sizeof(float) +
           (colour_.capacity() + colour_cells_.capacity() + colour_begin_.capacity()) *
               sizeof(std::int32_t);
  }
  /// Number of colours of the last grid swept (>= 1; at most 5 on a tet grid).
  [[nodiscard]] int colours() const { return static_cast<int>(colour_begin_.size()) - 1; }
  /// Colour of every cell of the last grid swept.
  [[nodiscard]] const std::vector<std::int32_t>& colouring() const { return colour_; }

 private:
  void build_colours(const EulerSolver& s);
  /// KrylovPreconditioner::roe: blocks_ and dinv_ at the iterate q (primitives wq, spectral
  /// radii rf per face), difference steps h per variable.
  void build_roe_blocks(const EulerSolver& s, const double* q, const double* wq, const double* rf,
                        double dt, double inv_cfl, const double* h);
  static constexpr std::size_t kBlock = 25;  ///< one 5 x 5 block, row-major
  /// Roe preconditioner, in single precision (it only preconditions; half the memory traffic
  /// of the sweeps): (1/2) dF/dq_j |S| per cell face slot, the inverse diagonal block per cell.
  std::vector<float> blocks_, dinv_;
  std::vector<double> R_, Rn_, lambda_, dq_, diag_, rf_, r2_;
  std::vector<double> wq_;         ///< the inner iterate's primitives (fixed over its sweeps)
  std::vector<double> dot_parts_;  ///< Newton-Krylov: per-block partial sums of a product
  std::vector<double> kv_, kz_, kq_, kr_;  ///< Newton-Krylov: basis, preconditioned basis, work
  std::vector<std::int32_t> colour_, colour_cells_, colour_begin_;
};

std::unique_ptr<TimeIntegrator> make_integrator(Integrator kind,
                                                InnerSolver inner = InnerSolver::rrk);

/// L2 over cells of R_rho / V (the density residual reported in StepInfo).
double density_residual(const EulerSolver& s, const double* R);

}  // namespace evtol::flow
