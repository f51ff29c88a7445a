#pragma once
// `aero: {type: cfd}` — the coupled flow model, first step (docs/coupling.md "The cfd model"):
// the compressible Euler solver on the vehicle's grid in a Moving Computational Domain driven by
// the rigid body through the stepping contract (paper §2.2 weak coupling: the flow advances
// with the body's motion over the step, the surface pressure gives the body's loads, the body
// advances, the grid follows). The body walls' loads come from the flow; the rotors are the
// control model's T = Aω², Q = Bω² (`rotors: control_model`) or actuator disks (`rotors:
// actuator`, aero/actuator_disk.hpp: blade-element loading from the local flow, spread as
// momentum, swirl and energy sources) until the rotor zones turn through the sliding mesh — a
// grid with blade walls or sliding interfaces is refused.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "evtol/aero/actuator_disk.hpp"
#include "evtol/aero/aero_model.hpp"
#include "evtol/flow/solver.hpp"

namespace evtol::flow {
class EulerSolver;
}  // namespace evtol::flow
namespace evtol::parallel {
class FlowPiece;
}
namespace evtol::mcd {
class SlidingExchange;
}
namespace evtol::loads {
class SurfaceIntegrator;
struct SurfaceLoads;
struct SurfacePlacement;
}  // namespace evtol::loads

namespace evtol::aero {

/// How the cfd model represents the rotors (`aero.params.rotors`; docs/coupling.md). One
/// representation per run; each sets up its part of the grid at construction and gives the
/// rotor loads of a step in advance().
enum class CfdRotors {
  control_model,  ///< T = Aω², Q = Bω² at the step's end speed; the grid has no rotor zones
  actuator,       ///< actuator disks in the flow (ActuatorDisks, docs/actuator-disk.md)
  /// Every rotor a zone `domain_<rotor>` of the grid with its blades (`wall_<rotor>`), turned by
  /// its own azimuth through the sliding exchange at `sliding_<rotor>_rotor` / `_body`; thrust,
  /// in-plane force and torque from the blades' pressure.
  resolved,
};

/// What happens when the physical step exceeds the explicit coupling's stable bound.
enum class StepCheck {
  error,  ///< refused (ConfigError at time.dt_s through the factory; RuntimeError in advance())
  warn,   ///< logged once; the run goes on (to study the divergence)
};

/// How the flow advances over a physical step (`aero.params.flow_step`, docs/coupling.md "Flow
/// step"). Both Crank–Nicolson variants are the flow solver's own integrator (one CN step of the
/// physical step, the grid placed at the slab's middle, so a sliding interface's overlap is
/// computed once per physical step); they differ in the pseudo-time solver of its inner iterations.
enum class CfdFlowStep {
  ssp_rk3,   ///< explicit sub-steps at the flow's stable step (the acoustic CFL of the grid)
  cn_lusgs,  ///< one Crank–Nicolson step of the physical step, solved by LU-SGS (flow/solver.hpp)
  cn_rrk,  ///< one Crank–Nicolson step, solved by two-stage rational Runge–Kutta (the paper's)
};

struct CfdParams {
  double air_density_kg_m3 = 1.225;
  double air_pressure_Pa = 101325.0;
  double cfl = 0.8;  ///< SSP-RK3 sub-steps per physical step: ceil(dt / stable_dt(cfl))
  CfdRotors rotors = CfdRotors::control_model;
  /// Outputs (docs/coupling.md "Outputs"), into `out_dir/cfd/` when out_dir is set: the load
  /// history per part (`loads.csv`, a row per accepted step, flushed as it goes) and, every
  /// `snapshot_every_steps` accepted steps (0 = none), a flow snapshot in `flow.pvd`.
  std::filesystem::path out_dir;
  int snapshot_every_steps = 0;
  ActuatorDiskOptions actuator;  ///< rotors: actuator
  StepCheck step_check = StepCheck::error;
  CfdFlowStep flow_step = CfdFlowStep::ssp_rk3;
  /// Crank–Nicolson: inner iterations per physical step at most, and the stopping criterion
  /// |R*_ρ|_L2 / |R*_ρ,0|_L2 < inner_drop (R* the CN residual, R*_0 its value at q^n;
  /// flow-solver.md).
  int inner_max = 30;
  double inner_drop = 1e-3;
  /// cn_lusgs: local pseudo-time CFL of the dual-time iteration (D += Λ/CFL_τ; 0: none, the
  /// physical term V/Δt alone, docs/actuator-disk.md "Inner solver"). cn_rrk keeps the flow
  /// solver's pseudo-time CFL (TimeOptions::inner_cfl).
  double pseudo_cfl = 0.0;
  /// cn_lusgs: the inner iterate whose far-field branches (and, with freeze_limiter, limiter
  /// values) are kept for the rest of the step (flow::TimeOptions::freeze_switches_at; -1: never).
  int freeze_switches_at = -1;
  bool freeze_limiter = false;
  /// cn_lusgs: > 0: Jacobian-free Newton–Krylov inner iterations, GMRES with at most this many
  /// vectors preconditioned by the LU-SGS sweeps (flow::TimeOptions::krylov_dim); 0: plain LU-SGS.
  int inner_krylov = 0;
  double krylov_tol = 0.05;
  /// The sweeps' Jacobian that preconditions GMRES (flow::TimeOptions::krylov_preconditioner).
  flow::KrylovPreconditioner krylov_preconditioner = flow::KrylovPreconditioner::rusanov;
  /// The flow's spatial scheme (`scheme:`, flow::read_scheme_options; default the solver's
  /// MUSCL + Venkatakrishnan + Roe with Harten's fix).
  flow::SchemeOptions scheme;
};

/// The explicit (weak) coupling's stable physical step (docs/coupling.md "Explicit coupling and
/// its step"). With the loads of a step held over the body's next step, a perturbation ξ = (v, Ω)
/// of the rigid velocity evolves as ξ_{n+1} = (I − Δt M⁻¹Z) ξ_n (Z: the walls' acoustic
/// impedance, loads::acoustic_impedance; M = diag(m, m, m, J) about the CG): stable iff
/// Δt λ_max(M⁻¹Z) < 2 (forward Euler on ξ' = −M⁻¹Z ξ).
struct ExplicitStepBound {
  double dt_max_s = 0.0;    ///< 2 / λ_max
  double lambda_max = 0.0;  ///< largest eigenvalue of M⁻¹Z [1/s]
  Eigen::Matrix<double, 6, 1> mode = Eigen::Matrix<double, 6, 1>::Zero();  ///< its eigenvector
  /// The mode in words: "roll", "pitch", "yaw", "x", "y" or "z" (its largest generalized-mass
  /// weighted component).
  std::string dominant;
};
ExplicitStepBound explicit_step_bound(const Eigen::Matrix<double, 6, 6>& impedance, double mass_kg,
                                      const Eigen::Matrix3d& inertia_kg_m2);

/// Where a coupled step's time goes (CPU seconds of the process, core::cpu_seconds, summed over
/// the model's advance()/commit() calls; bench/coupled_step.cpp): the flow's sub-steps less the
/// interfaces, the sliding exchange (begin of step, ghost states, overlap recomputes, interface
/// fluxes), the wall loads (pressure and integrals), the outputs (load history, snapshots). And,
/// with Crank–Nicolson, the inner iterations: their sum, the steps that ended at inner_max
/// without meeting inner_drop, and the largest final drop.
struct CfdStepCost {
  double flow_s = 0.0, interfaces_s = 0.0, loads_s = 0.0, output_s = 0.0;
  long substeps = 0, steps = 0;
  /// Crank–Nicolson: inner iterations (LU-SGS sweeps or RRK iterations) summed over the steps,
  /// their most in one step, the steps whose inner residual did not reach `inner_drop` within
  /// `inner_max`, and the largest final drop; every scheme: residual evaluations.
  long inner_sweeps = 0, inner_sweeps_max = 0, inner_unconverged = 0;
  double worst_inner_drop = 0.0;
  long residual_evaluations = 0;
};

class CfdModel final : public AeroModel {
 public:
  /// `grid` in the body frame (x_body); throws ConfigError naming the grid for boundaries the
  /// model cannot take.
  CfdModel(std::shared_ptr<const mesh::TetMesh> grid, const config::VehicleConfig& vehicle,
           const CfdParams& params);
  ~CfdModel() override;
  [[nodiscard]] std::string_view type() const override { return "cfd"; }
  [[nodiscard]] Coupling coupling() const override { return Coupling::kTimeAccurate; }
  void evaluate(const AeroInput& in, AeroLoads& out) override;
  void advance(const StepMotion& motion, AeroLoads& out) override;
  void commit(const StepEnd& end) override;
  void rollback() override;
  void save_state(std::vector<std::uint8_t>& out) const override;
  void restore_state(std::span<const std::uint8_t> blob) override;

  /// Flow sub-steps of the last advance() (for reports and tests).
  [[nodiscard]] int last_substeps() const { return last_substeps_; }
  /// Crank–Nicolson: inner iterations and final residual drop of the last advance().
  [[nodiscard]] int last_inner_iterations() const { return last_inner_; }
  [[nodiscard]] double last_residual_drop() const { return last_drop_; }
  /// The actuator disks (rotors: actuator), else null.
  [[nodiscard]] const ActuatorDisks* disks() const { return disks_.get(); }
  /// Accumulated cost by component since construction (or reset_cost()).
  [[nodiscard]] const CfdStepCost& cost() const { return cost_; }
  void reset_cost() { cost_ = CfdStepCost{}; }
  /// The explicit coupling's stable physical step for this grid and vehicle.
  [[nodiscard]] const ExplicitStepBound& step_bound() const { return bound_; }
  /// The flow solver (its grid placed at the last advance()'s end; for tests and benchmarks).
  [[nodiscard]] const flow::EulerSolver& flow_solver() const { return *solver_; }
  /// The sliding exchange (rotors: resolved), else null.
  [[nodiscard]] const mcd::SlidingExchange* sliding_exchange() const { return exchange_.get(); }
  /// The surface loads of the last advance() (every part, per rotor power and pressure work).
  [[nodiscard]] const loads::SurfaceLoads& surface_loads() const { return *surf_; }

 private:
  struct Motion;
  struct RotorSpin;
  struct TimedExchange;
  void setup_resolved_rotors(const config::VehicleConfig& vehicle);
  std::shared_ptr<const mesh::TetMesh> grid_;
  CfdParams params_;
  std::vector<double> a_, b_;
  std::unique_ptr<Motion> motion_;
  std::unique_ptr<flow::EulerSolver> solver_;
  std::unique_ptr<loads::SurfaceIntegrator> integrator_;
  std::unique_ptr<loads::SurfaceLoads> surf_;
  std::unique_ptr<ActuatorDisks> disks_;
  std::vector<double> q_committed_, face_p_;
  double t_committed_ = 0.0;
  int last_substeps_ = 0;
  int last_inner_ = 0;
  double last_drop_ = 0.0;
  void write_history_row(double t);
  void write_snapshot(double t);
  /// The solver's flow field as a .vtu on the grid as the domain places it at t (body frame,
  /// each rotor zone turned to its azimuth then).
  void write_flow_vtu(const std::filesystem::path& file, double t) const;
  std::vector<std::shared_ptr<RotorSpin>> spins_;  ///< resolved: one per rotor, vehicle order
  // outputs: load history and snapshots (their positions are part of the saved state)
  std::unique_ptr<std::ofstream> history_;
  std::uint64_t history_bytes_ = 0;  ///< restored: the history's length at the checkpoint
  bool history_restored_ = false;
  std::int64_t step_ = 0;  ///< accepted steps
  std::vector<std::pair<double, std::string>> snapshots_;
  std::vector<std::string> rotor_names_;
  std::unique_ptr<mcd::SlidingExchange> exchange_;
  std::unique_ptr<TimedExchange> timed_exchange_;  ///< the exchange as the solver calls it
  CfdStepCost cost_;
  ExplicitStepBound bound_;
  bool warned_step_ = false;
  // Under mpirun (docs/mpi.md "The coupled loop"): this rank's piece of the grid (grid_ is then
  // the piece), the wall faces it owns (boundary-local in the piece) and their places among the
  // whole grid's boundary faces, whose pressure and placed geometry rank 0 gathers to integrate
  // the loads in the whole grid's face order; every rank then flies on rank 0's loads.
  std::unique_ptr<parallel::FlowPiece> piece_;
  std::vector<std::int32_t> wall_faces_;   ///< boundary-local faces whose pressure is read
  std::vector<std::int32_t> wall_global_;  ///< piece: wall_faces_[i] in the whole grid
  std::int64_t global_boundary_faces_ = 0;
  std::vector<double> rows_, global_p_, global_area_, global_centroid_, loads_buf_;
  void map_owned_walls(const mesh::TetMesh& global);
  void integrate_loads(const loads::SurfacePlacement& where, std::span<const double> omega,
                       AeroLoads& out);
  [[nodiscard]] bool writer() const;
};

}  // namespace evtol::aero
