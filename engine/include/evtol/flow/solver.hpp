#pragma once
// Cell-centred finite-volume solver of the compressible Euler equations on a TetMesh.
//
// Residual (one evaluation):
//   1. primitives per cell (+ positivity check), boundary ghost states per boundary face;
//   2. (2nd order) cell gradients of the primitives (weighted least squares, w = 1/|d|^2, by
//      default, or Green-Gauss) and a cell limiter (Venkatakrishnan by default, Barth-Jespersen,
//      or none);
//   3. face loop: MUSCL face states, Roe flux with Harten's fix on faces with normal speed V_g;
//      each face writes only its own flux slot;
//   4. cell loop: each cell gathers its 4 face fluxes with their signs.
// Steps 3 and 4 make the OpenMP loops race-free without colouring or atomics, and the result
// is bitwise independent of the thread count (no floating-point reduction order depends on it).
#include <cstdint>
#include <string>
#include <vector>

#include "evtol/flow/euler.hpp"
#include "evtol/mesh/tet_mesh.hpp"

namespace evtol::flow {

enum class Limiter { none, barth_jespersen, venkatakrishnan };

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
  double venkat_k = 5.0;  ///< Venkatakrishnan: eps^2 = (K h)^3, h = V^(1/3)
  EntropyFix entropy_fix{};
};

enum class BcType {
  slip_wall,           ///< mirror ghost: zero normal velocity relative to the face
  symmetry,            ///< same as slip wall for the Euler equations
  farfield,            ///< characteristic (Riemann invariants) with a free-stream state
  supersonic_inflow,   ///< all from the given state
  supersonic_outflow,  ///< all extrapolated
  subsonic_inflow,     ///< rho and velocity given, p extrapolated
  subsonic_outflow,    ///< p given, rho and velocity extrapolated
};

struct BoundaryCondition {
  BcType type = BcType::slip_wall;
  double rho = 1.0;             ///< reference state (free stream, inflow, or unused)
  double vel[3] = {0, 0, 0};
  double p = 1.0 / 1.4;         ///< also the back pressure of subsonic_outflow
};

enum class Integrator {
  explicit_euler,       ///< one stage (used by the benchmark as the rhoCentralFoam analogue)
  ssp_rk3,              ///< Shu-Osher three-stage SSP Runge-Kutta
  crank_nicolson_rrk,   ///< Crank-Nicolson in physical time, dual time with 2-stage rational RK
};

struct TimeOptions {
  Integrator integrator = Integrator::ssp_rk3;
  double cfl = 0.8;             ///< explicit CFL, or CN's physical dt = cfl * global explicit dt
  double dt = 0.0;              ///< fixed physical dt if > 0
  bool local_time_step = false; ///< explicit schemes: per-cell dt (steady states only)
  /// Local time stepping: cap each cell's dt at this multiple of the smallest one (0: no cap). On
  /// the sphere the uncapped pseudo-time iteration oscillates for ever; a cap of 5 converges like
  /// time-accurate stepping (docs/flow-solver.md).
  double local_dt_max_ratio = 0.0;
  int inner_max = 30;           ///< CN: max rational-RK iterations per step
  double inner_drop = 1e-3;     ///< CN: stop when |R*| / |R*_0| < inner_drop
  double inner_cfl = 2.0;       ///< CN: local pseudo-time CFL
};

/// Integrals over the domain: sum of q V.
struct Totals {
  double mass = 0, momentum[3] = {0, 0, 0}, energy = 0;
};

struct StepInfo {
  double dt = 0;
  int residual_evaluations = 0;
  int inner_iterations = 0;
  double residual_drop = 1.0;  ///< CN: final |R*|/|R*_0|
  double density_residual = 0; ///< L2 of d(rho)/dt
};

class EulerSolver {
 public:
  /// bcs has one entry per boundary tag of mesh (mesh.boundary_names order).
  EulerSolver(const mesh::TetMesh& mesh, SchemeOptions scheme, std::vector<BoundaryCondition> bcs);

  [[nodiscard]] const mesh::TetMesh& mesh() const { return mesh_; }
  [[nodiscard]] const SchemeOptions& scheme() const { return scheme_; }
  [[nodiscard]] int n_cells() const { return nc_; }

  /// Conserved state, 5 per cell.
  std::vector<double>& q() { return q_; }
  [[nodiscard]] const std::vector<double>& q() const { return q_; }
  /// Sets every cell from a primitive-state function w(x) evaluated at the cell centroid.
  template <class F>
  void set_primitive(F&& w_of_x) {
    for (int c = 0; c < nc_; ++c) {
      double w[5];
      w_of_x(&mesh_.cell_centroid[3 * static_cast<std::size_t>(c)], w);
      prim_to_cons(w, scheme_.gamma, &q_[5 * static_cast<std::size_t>(c)]);
    }
  }
  /// Primitive state of every cell (5 per cell).
  [[nodiscard]] std::vector<double> primitive() const;

  /// Face normal grid speed V_g per face (zero on a fixed grid; the moving domain sets it).
  std::vector<double>& face_grid_speed() { return vg_; }

  /// Residual R(q) = sum over faces of F S (out of each cell), 5 per cell. If lambda != null it
  /// receives per cell sum_f (|u.n - V_g| + c) S_f (for time steps). Throws PhysicsError if q has
  /// a non-positive density or pressure or a NaN (naming the cell, its position and its state).
  void residual(const double* q, double* R, double* lambda = nullptr);

  /// Advances by one physical step. On a PhysicsError the state is restored to the last good
  /// one (before the step) and the error is rethrown with time and step added.
  StepInfo step(const TimeOptions& opt);

  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] long step_count() const { return step_; }
  void set_time(double t) { time_ = t; }
  [[nodiscard]] Totals totals() const;
  /// Global explicit time step CFL * min_c V_c / lambda_c for the current state.
  double stable_dt(double cfl);

  /// Gradients (3 per variable, 15 per cell) of the last residual evaluation (2nd order only).
  [[nodiscard]] const std::vector<double>& gradients() const { return grad_; }
  /// Per boundary face, where its ghost value sits: the mirror image of the owner centroid for
  /// slip walls and symmetry planes, the face centroid otherwise.
  [[nodiscard]] const std::vector<double>& ghost_points() const { return ghost_x_; }
  /// Limiter values (5 per cell) of the last residual evaluation.
  [[nodiscard]] const std::vector<double>& limiter_values() const { return psi_; }
  /// Face fluxes F S (5 per face, out of the owner) of the last residual evaluation. On a slip
  /// wall the momentum part is p_w S: the wall pressure the scheme actually applies.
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
  /// Computes the limiter for w, wb, grad into psi (5 per cell).
  void compute_limiter(const double* w, const double* wb, const double* grad, double* psi) const;
  /// Ghost (boundary) primitive state for boundary face b from the interior state wi.
  void boundary_state(int b, const double* wi, double* wb) const;

  /// Bytes held by the solver's arrays (not the mesh).
  [[nodiscard]] std::size_t memory_bytes() const;

 private:
  void check_state_or_throw(const double* q) const;
  void compute_primitives(const double* q);
  void explicit_dt(const double* lambda, double cfl, bool local, double* dt_cell, double& dt_global,
                   double max_ratio = 0.0) const;

  const mesh::TetMesh& mesh_;
  SchemeOptions scheme_;
  std::vector<BoundaryCondition> bc_;
  std::vector<std::uint8_t> bface_bc_;  ///< BC index per boundary face
  int nc_ = 0, nf_ = 0, ni_ = 0, nb_ = 0;
  // geometry derived once
  std::vector<double> face_mag_;     ///< |S| per face
  std::vector<double> ghost_x_;      ///< 3 per boundary face: where the ghost value sits
  std::vector<double> lsq_inv_;      ///< 6 per cell: inverse of sum w d d^T (xx,xy,xz,yy,yz,zz)
  std::vector<double> cell_h3_;      ///< Venkatakrishnan eps^2 = (K h)^3 per cell
  std::vector<double> gg_owner_w_;   ///< Green-Gauss: owner weight per interior face (if used)
  mutable std::vector<double> gg_tmp_;  ///< Green-Gauss: gradients of the previous correction pass
  std::vector<double> vg_;
  // state and work arrays
  std::vector<double> q_, w_, wb_, grad_, psi_, flux_, lambda_;
  std::vector<double> q0_, r0_, r1_, rn_, dtc_, g1_;
  double time_ = 0;
  long step_ = 0;
};

}  // namespace evtol::flow
