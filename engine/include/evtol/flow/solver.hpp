#pragma once
// Cell-centred finite-volume solver of the compressible Euler equations on a TetMesh, in ALE form
// on a grid whose zones may move rigidly (the Moving Computational Domain, engine/src/mcd).
//
// One residual evaluation is a chain of kernels (evtol/flow/kernels.hpp) run over ranges:
//   1. primitives per cell (a flag, raised here with the cell named), local ghost states per
//      boundary face, then the FaceExchange's ghost states for non-local faces (if any);
//   2. (2nd order) cell gradients of the primitives (weighted least squares, w = 1/|d|^2, by
//      default, or Green-Gauss) and a cell limiter (Venkatakrishnan by default, Barth-Jespersen,
//      van Leer, or none), which turns the gradients into limited slopes;
//   3. face loop: MUSCL face states, Roe flux with Harten's fix on faces with normal speed V_g;
//      each face writes only its own flux slot; then the FaceExchange's interface fluxes;
//   4. cell loop: each cell gathers its 4 face fluxes with their signs.
// Steps 3 and 4 make the OpenMP loops race-free without colouring or atomics, and the result
// is bitwise independent of the thread count (no floating-point reduction order depends on it).
//
// The geometry (FlowGeometry) is state: a GridMotion places it for every residual evaluation
// (explicit stages: the instant of the stage; Crank-Nicolson: the mid-step configuration of the
// step's time slab). The integrators (evtol/flow/integrators.hpp) are strategies over residual().
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "evtol/flow/boundary.hpp"
#include "evtol/flow/euler.hpp"
#include "evtol/flow/geometry.hpp"
#include "evtol/flow/kernels.hpp"
#include "evtol/flow/source.hpp"
#include "evtol/mesh/tet_mesh.hpp"

namespace evtol::flow {

/// Cell-gradient reconstruction. The 4-neighbour least-squares stencil of a tetrahedron can
/// amplify: the face increment r_f . grad reaches 2.3 times the largest neighbour difference on
/// the sphere grids, and unlimited MUSCL then blows up there (docs/flow-solver.md). Green-Gauss
/// with distance-weighted face values stays below 1.15 on the same grids.
enum class Gradient { least_squares, green_gauss };

/// OpenMP threads used by the flow loops (wraps omp_set_num_threads / omp_get_max_threads).
void set_num_threads(int n);
int num_threads();

struct SchemeOptions {
  double gamma = 1.4;
  int order = 2;  ///< 1: piecewise constant; 2: MUSCL
  Limiter limiter = Limiter::venkatakrishnan;
  Gradient gradient = Gradient::least_squares;
  int gg_corrections = 2;  ///< Green-Gauss: skewness-correction passes (0: plain distance-weighted)
  /// Venkatakrishnan: eps_v^2 = (K h / L)^3 s_v^2, h = V^(1/3), s_v the cell's scale of variable
  /// v (rho, c, rho c^2): scale-free (docs/flow-solver.md)
  double venkat_k = 5.0;
  /// L of the threshold above (grid units, m); 0: the grid's largest bounding-box side
  /// (grid_reference_length). A partitioned run must pass the whole grid's value.
  double venkat_length = 0.0;
  /// Venkatakrishnan: eps_v is also capped at venkat_range (w_max - w_min), the local range of
  /// the cell and its face neighbours (0: the threshold alone, the default). 0.5 keeps the
  /// limiter active, amplitude-free, on perturbations below eps_v: without it the unlimited
  /// reconstruction grows rounding noise ~100x per local time step in flat cells; but it also
  /// clips smooth extrema (the M = 0.05 vortex keeps 0.76 of its kinetic energy instead of
  /// 0.99), so it is not the default; the isolated-rotor hover sets it (HoverCfdOptions)
  /// (docs/flow-solver.md, "Range cap").
  double venkat_range = 0.0;
  EntropyFix entropy_fix{};
  LowMachFix low_mach = LowMachFix::none;  ///< low-Mach correction of the Roe dissipation
};

enum class Integrator {
  explicit_euler,      ///< one stage (used by the benchmark as the rhoCentralFoam analogue)
  ssp_rk3,             ///< Shu-Osher three-stage SSP Runge-Kutta
  crank_nicolson_rrk,  ///< Crank-Nicolson in physical time, dual time with 2-stage rational RK
};

/// How Crank-Nicolson's implicit step is solved in pseudo time (docs/flow-solver.md).
enum class InnerSolver : std::uint8_t {
  rrk,     ///< explicit two-stage rational Runge-Kutta (the paper's)
  lu_sgs,  ///< matrix-free implicit LU-SGS (Jameson & Yoon; Sharov & Nakahashi)
};

/// The Jacobian approximation of the linear LU-SGS sweeps that precondition Newton-Krylov
/// (docs/flow-solver.md "Inner solver lu_sgs").
enum class KrylovPreconditioner : std::uint8_t {
  /// First-order Rusanov splitting: scalar diagonal, the flux Jacobian A_j less the face's
  /// spectral radius off the diagonal (the plain LU-SGS's operator).
  rusanov,
  /// The first-order Roe flux's own Jacobian (by differences, every face, once per physical
  /// step): 5 x 5 diagonal blocks, inverted, and off-diagonal blocks; the walls and the far
  /// field keep the Rusanov splitting.
  roe,
};

struct TimeOptions {
  Integrator integrator = Integrator::ssp_rk3;
  InnerSolver inner_solver = InnerSolver::rrk;  ///< CN: the pseudo-time solver
  double cfl = 0.8;              ///< explicit CFL, or CN's physical dt = cfl * global explicit dt
  double dt = 0.0;               ///< fixed physical dt if > 0
  bool local_time_step = false;  ///< explicit schemes: per-cell dt (steady states only)
  /// Local time stepping: cap each cell's dt at this multiple of the smallest one (0: no cap). On
  /// the sphere the uncapped pseudo-time iteration oscillates for ever; a cap of 5 converges like
  /// time-accurate stepping (docs/flow-solver.md).
  double local_dt_max_ratio = 0.0;
  int inner_max = 30;        ///< CN: max rational-RK iterations per step
  double inner_drop = 1e-3;  ///< CN: stop when |R*| / |R*_0| < inner_drop
  double inner_cfl = 2.0;    ///< CN + RRK: local pseudo-time CFL
  /// CN + LU-SGS: local pseudo-time CFL (V/dtau = Lambda/CFL; 0: no pseudo-time term, Newton-like)
  double lusgs_cfl = 0.0;
  /// CN + LU-SGS: the inner iterate whose far-field branches (and, with freeze_limiter, limiter
  /// values) are kept for the rest of the step (SwitchMode; 0: those of q^n, k: the k-th
  /// iterate's; -1: never).
  int freeze_switches_at = -1;
  /// Freeze the limiter values too. Off by default: a limiter kept from an early iterate of a
  /// step in which the flow changes much (an impulsive actuator-disk start) leaves new steep
  /// gradients unlimited, and the step diverged so (docs/actuator-disk.md "Inner solver").
  bool freeze_limiter = false;
  /// CN + LU-SGS: > 0: each inner iteration a Newton step solved by GMRES with at most this many
  /// Krylov vectors, preconditioned by the LU-SGS sweeps (Jacobian-free Newton-Krylov); 0: the
  /// plain LU-SGS iteration.
  int krylov_dim = 0;
  double krylov_tol = 0.05;  ///< GMRES: stop at |r| < krylov_tol |r_0| of the Newton step
  /// CN + LU-SGS with krylov_dim: the Jacobian of the linear sweeps that precondition GMRES.
  KrylovPreconditioner krylov_preconditioner = KrylovPreconditioner::rusanov;
  /// CN: also stop when dt |R*_rho / V|_L2 (the step's density equation, in density units) is
  /// below this (0: off).
  double inner_abs = 0.0;
};

/// Integrals over the domain: sum of q V.
struct Totals {
  double mass = 0, momentum[3] = {0, 0, 0}, energy = 0;
};

struct StepInfo {
  double dt = 0;
  int residual_evaluations = 0;
  int inner_iterations = 0;
  double residual_drop = 1.0;   ///< CN: final |R*|/|R*_0|
  int krylov_iterations = 0;    ///< CN + LU-SGS with krylov_dim: GMRES iterations of the step
  double density_residual = 0;  ///< L2 of d(rho)/dt
};

/// Places the grid for a residual evaluation: for the instant t0 (t1 == t0) or for the time slab
/// [t0, t1] (Crank-Nicolson: the mid-step configuration and the slab's mean face speeds). The
/// moving domain (evtol/mcd/moving_domain.hpp) implements it.
class GridMotion {
 public:
  virtual ~GridMotion() = default;
  virtual void place(double t0, double t1, FlowGeometry& geometry) = 0;
};

/// How residual() treats its switches: the cell limiter (2nd order with a limiter) and the
/// inflow/outflow branch of every subsonic far-field face (a jump in the ghost's entropy and
/// tangential velocity at zero normal speed). An implicit step's inner iterations stall when
/// these switch between iterates (measured: docs/actuator-disk.md "Inner solver"); with them
/// kept from one iterate the residual is a smooth function of the state and the iteration
/// converges [freezing the limiter: Venkatakrishnan, J. Comput. Phys. 118 (1995) 120].
enum class SwitchMode : std::uint8_t {
  live,    ///< decided by the state being evaluated (the default)
  record,  ///< the same, and the limiter values psi and far-field branches kept
  frozen,  ///< the kept psi times this state's unlimited gradients, the kept branches
};

class TimeIntegrator;
class EulerSolver;

/// The seam for a distributed run (engine/src/parallel/mpi, docs/mpi.md): the solver holds one
/// rank's piece of the grid, whose cells are owned or halo copies. Reductions then run over the
/// owned cells only and are completed across ranks in a rank-count-independent order.
class CellReduction {
 public:
  virtual ~CellReduction() = default;
  /// 1 for the cells this rank owns, 0 for halo copies (n_cells entries).
  [[nodiscard]] virtual const std::uint8_t* owned() const = 0;
  /// The minimum over all ranks of the ranks' minima (exact in any order).
  [[nodiscard]] virtual double global_min(double local_min) const = 0;
  /// For k < ncomp, out[k] = the sum over all cells of the grid, added in global cell order (as
  /// the serial loop does), of v[ncomp * c + k] (n_cells * ncomp values, read on owned cells);
  /// returns the global cell count. The same result on every rank.
  virtual long global_ordered_sums(const double* v, int ncomp, double* out) const = 0;
  /// The global index of every local cell (n_cells entries).
  [[nodiscard]] virtual const std::int32_t* global_cell() const = 0;
  /// The sum over all ranks (mod 2^64: exact in any order).
  [[nodiscard]] virtual std::uint64_t global_sum(std::uint64_t local) const = 0;
  /// Replaces the halo cells' 5 values per cell of `field` (StateLayout, n_cells cells) with
  /// their owners' (collective): of the halo cells of grid_colouring() colour `colour` only (the
  /// updates of that colour of a colour-ordered sweep), or of every halo cell (colour < 0).
  virtual void refresh_halo(double* field, int colour) const = 0;
  /// The colour of every local cell in greedy_colouring() of the whole grid (n_cells entries),
  /// and in `n_colours` the whole grid's colour count: a sweep colour by colour then runs as the
  /// serial one does, with refresh_halo after each colour.
  [[nodiscard]] virtual const std::int32_t* grid_colouring(int& n_colours) const = 0;
};

/// out[k] = sum over the grid's cells c, in cell order, of v[ncomp * c + k] (v: n_cells * ncomp
/// values); completed across ranks in global cell order in a distributed run, so that every
/// rank count gives the serial bits. Returns the grid's (global) cell count.
long ordered_cell_sums(const EulerSolver& s, const double* v, int ncomp, double* out);

/// A digest of the conserved state: the sum mod 2^64 over the grid's cells of FNV-1a 64 of the
/// cell's global index and its five values' bits. Any rank count gives the serial digest (an
/// integer sum), and a change of any bit changes it (but with probability 2^-64).
std::uint64_t state_digest(const EulerSolver& s);

class EulerSolver {
 public:
  /// bcs has one entry per boundary tag of mesh (mesh.boundary_names order).
  EulerSolver(const mesh::TetMesh& mesh, SchemeOptions scheme, std::vector<BoundaryCondition> bcs);
  ~EulerSolver();
  EulerSolver(const EulerSolver&) = delete;
  EulerSolver& operator=(const EulerSolver&) = delete;

  [[nodiscard]] const mesh::TetMesh& mesh() const { return mesh_; }
  [[nodiscard]] const SchemeOptions& scheme() const { return scheme_; }
  [[nodiscard]] int n_cells() const { return nc_; }
  [[nodiscard]] const std::vector<BoundaryCondition>& boundary_table() const { return bc_; }

  /// Conserved state, StateLayout per cell.
  std::vector<double>& q() { return q_; }
  [[nodiscard]] const std::vector<double>& q() const { return q_; }
  /// Sets every cell from a primitive-state function w(x) evaluated at the (current) cell centroid.
  template <class F>
  void set_primitive(F&& w_of_x) {
    const double* xc = geom_.cell_centroid();
    for (int c = 0; c < nc_; ++c) {
      double w[5];
      w_of_x(xc + VectorLayout::at(c, 0), w);
      prim_to_cons(w, scheme_.gamma, &q_[StateLayout::at(c, 0)]);
    }
  }
  /// Primitive state of every cell (StateLayout per cell).
  [[nodiscard]] std::vector<double> primitive() const;

  // ---- geometry and motion ----
  [[nodiscard]] FlowGeometry& geometry() { return geom_; }
  [[nodiscard]] const FlowGeometry& geometry() const { return geom_; }
  /// The grid's motion (non-owning; null: the grid stays where it is). Integrators call
  /// place_grid() before every residual evaluation.
  void set_motion(GridMotion* motion) { motion_ = motion; }
  [[nodiscard]] GridMotion* motion() const { return motion_; }
  /// Places the grid for [t0, t1] through the motion (no-op without one).
  void place_grid(double t0, double t1) {
    if (motion_) motion_->place(t0, t1, geom_);
  }
  /// Face normal grid speed V_g per face (zero on a fixed grid; the moving domain sets it).
  std::vector<double>& face_grid_speed() { return geom_.face_grid_speed_mut(); }

  // ---- non-local boundaries ----
  /// The exchange that serves the BcType::exchange faces (non-owning). residual() throws
  /// std::logic_error if the table has exchange faces and none is set.
  void set_exchange(FaceExchange* exchange) { exchange_ = exchange; }

  /// Distributed run: reductions over owned cells, completed across ranks (non-owning; null:
  /// serial).
  void set_reduction(const CellReduction* reduction) { reduction_ = reduction; }
  [[nodiscard]] const CellReduction* reduction() const { return reduction_; }

  // ---- volume sources ----
  /// Body forces and heat added to every residual evaluation (non-owning; null: none), e.g. the
  /// actuator-disk rotors (aero/actuator_disk.hpp).
  void set_source(const CellSource* source) { source_ = source; }

  // ---- frozen switches ----
  /// Sets how the following residual() calls treat the far-field branches and (if
  /// with_limiter) the limiter; without it the limiter stays live. frozen needs a residual
  /// evaluated in record mode on this grid before (std::logic_error otherwise).
  void set_switch_mode(SwitchMode mode, bool with_limiter = true) {
    switch_mode_ = mode;
    limiter_mode_ = with_limiter ? mode : SwitchMode::live;
  }
  [[nodiscard]] SwitchMode switch_mode() const { return switch_mode_; }
  [[nodiscard]] SwitchMode limiter_mode() const { return limiter_mode_; }

  /// Residual R(q) = sum over faces of F S (out of each cell), StateLayout per cell, on the grid
  /// as it is placed now. If lambda != null it receives per cell sum_f (|u.n - V_g| + c) S_f (for
  /// time steps). Throws PhysicsError if q has a non-positive density or pressure or a NaN (naming
  /// the cell, its position and its state).
  void residual(const double* q, double* R, double* lambda = nullptr);

  /// Advances by one physical step with the integrator TimeOptions names. On a PhysicsError the
  /// state is restored to the last good one (before the step) and the error is rethrown with time
  /// and step added.
  StepInfo step(const TimeOptions& opt);

  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] long step_count() const { return step_; }
  void set_time(double t) { time_ = t; }
  /// A resumed run (checkpoint): time and steps taken so far.
  void set_clock(double t, long steps) {
    time_ = t;
    step_ = steps;
  }
  /// Integrators: the step is done.
  void advance_clock(double dt) {
    time_ += dt;
    ++step_;
  }
  /// The state at the start of the step in progress (q^n; the integrators' reference).
  [[nodiscard]] const std::vector<double>& step_start_state() const { return q0_; }
  /// Conserved totals over the grid (over all ranks' owned cells in a distributed run).
  [[nodiscard]] Totals totals() const;
  /// Global explicit time step CFL * min_c V_c / lambda_c for the current state (grid placed at
  /// the current time).
  double stable_dt(double cfl);
  /// dt_c = CFL V_c / lambda_c [Blazek, Eq. (6.18)]: per cell into dt_cell (if non-null; the
  /// global minimum everywhere unless local), the minimum into dt_global; local steps capped at
  /// max_ratio times the minimum (if > 0).
  void explicit_dt(const double* lambda, double cfl, bool local, double* dt_cell, double& dt_global,
                   double max_ratio = 0.0) const;
  /// Throws PhysicsError naming the first cell with a broken state (owned cells only in a
  /// distributed run: a halo copy's primitives are replaced by its owner's before use).
  void check_state_or_throw(const double* q) const;

  /// Limited slopes psi grad (GradientLayout per cell) of the last residual evaluation (2nd
  /// order only; the gradients themselves with limiter none).
  [[nodiscard]] const std::vector<double>& gradients() const { return grad_; }
  /// Per boundary face, where its ghost value sits: the mirror image of the owner centroid for
  /// slip walls and symmetry planes, the face centroid otherwise (current configuration).
  [[nodiscard]] const std::vector<double>& ghost_points() const { return geom_.ghost_points(); }
  /// Face fluxes F S (StateLayout per face, out of the owner) of the last residual evaluation. On
  /// a slip wall the momentum part is p_w S: the wall pressure the scheme actually applies.
  [[nodiscard]] const std::vector<double>& face_fluxes() const { return flux_; }
  /// Computes least-squares gradients of an arbitrary cell field w (5 per cell) with boundary
  /// values wb (5 per boundary face, located at ghost_points()) into grad (15 per cell).
  void least_squares_gradient(const double* w, const double* wb, double* grad) const;
  /// Green-Gauss gradients, grad = (1/V) sum_f w_f S_f, with w_f the face-distance-weighted mean of
  /// the two cells (interior faces), the wall state (w + mirror(w))/2 (slip walls, symmetry) or the
  /// ghost state (other boundaries).
  void green_gauss_gradient(const double* w, const double* wb, double* grad) const;
  /// The gradient selected by SchemeOptions::gradient.
  void gradient(const double* w, const double* wb, double* grad) const;
  /// Computes the cell limiter for w, wb, grad into psi (5 per cell; 1 for none).
  void compute_limiter(const double* w, const double* wb, const double* grad, double* psi) const;
  /// Ghost (boundary) primitive state for boundary face b from the interior state wi.
  void boundary_state(int b, const double* wi, double* wb) const;

  /// Bytes held by the solver's arrays (not the mesh).
  [[nodiscard]] std::size_t memory_bytes() const;

 private:
  [[nodiscard]] ResidualFields fields(const double* q, double* R, double* lambda);
  void compute_primitives(const double* q);

  const mesh::TetMesh& mesh_;
  SchemeOptions scheme_;
  std::vector<BoundaryCondition> bc_;
  FlowGeometry geom_;
  GridMotion* motion_ = nullptr;
  FaceExchange* exchange_ = nullptr;
  const CellSource* source_ = nullptr;
  const CellReduction* reduction_ = nullptr;
  bool has_exchange_faces_ = false;
  int nc_ = 0, nf_ = 0, ni_ = 0, nb_ = 0;
  mutable std::vector<double> gg_tmp_;  ///< Green-Gauss: gradients of the previous correction pass
  // state and work arrays
  std::vector<double> q_, q0_, w_, wb_, grad_, flux_;
  std::vector<double> psi_;  ///< limiter values kept by SwitchMode::record (StateLayout per cell)
  std::vector<std::int8_t> side_;  ///< far-field branches kept by SwitchMode::record (2 per bface)
  SwitchMode switch_mode_ = SwitchMode::live;   ///< far-field branches
  SwitchMode limiter_mode_ = SwitchMode::live;  ///< limiter values
  std::unique_ptr<TimeIntegrator> integrator_;
  Integrator integrator_kind_ = Integrator::ssp_rk3;
  InnerSolver inner_kind_ = InnerSolver::rrk;
  double time_ = 0;
  long step_ = 0;
  double last_dt_ = 0.0;  ///< dt of the last step (s): the next step's hint to the exchange
};

}  // namespace evtol::flow
