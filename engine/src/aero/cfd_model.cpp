#include "evtol/aero/cfd_model.hpp"

#include <fmt/format.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "evtol/core/cpu_clock.hpp"
#include "evtol/core/error.hpp"
#include "evtol/core/io.hpp"
#include "evtol/core/log.hpp"
#include "evtol/flow/case.hpp"
#include "evtol/flow/geometry.hpp"
#include "evtol/flow/solver.hpp"
#include "evtol/loads/surface_loads.hpp"
#include "evtol/mcd/moving_domain.hpp"
#include "evtol/mcd/sliding_exchange.hpp"
#include "evtol/mesh/vtu_writer.hpp"
#include "evtol/parallel/ranks.hpp"
#include "evtol/record/checkpoint.hpp"

namespace evtol::aero {
namespace {

constexpr const char* kBlobMagic = "evtolsim-cfd-flow-2";  // 2: step, outputs' positions

bool starts_with(const std::string& s, std::string_view p) {
  return std::string_view(s).substr(0, p.size()) == p;
}

}  // namespace

ExplicitStepBound explicit_step_bound(const Eigen::Matrix<double, 6, 6>& impedance, double mass_kg,
                                      const Eigen::Matrix3d& inertia_kg_m2) {
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
  m.topLeftCorner<3, 3>() = mass_kg * Eigen::Matrix3d::Identity();
  m.bottomRightCorner<3, 3>() = inertia_kg_m2;
  // Z x = λ M x (Z symmetric ≥ 0, M symmetric > 0): real λ ≥ 0, M-orthogonal modes.
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(impedance, m);
  if (es.info() != Eigen::Success)
    throw RuntimeError("explicit_step_bound: the vehicle's mass matrix is not positive definite");
  ExplicitStepBound b;
  b.lambda_max = std::max(0.0, es.eigenvalues()(5));
  b.mode = es.eigenvectors().col(5);
  b.dt_max_s = b.lambda_max > 0.0 ? 2.0 / b.lambda_max : std::numeric_limits<double>::infinity();
  static constexpr const char* kNames[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  // The mode's kinetic energy per component: ½ ξ_k (M ξ)_k.
  const Eigen::Matrix<double, 6, 1> e = b.mode.cwiseProduct(m * b.mode).cwiseAbs();
  Eigen::Index k = 0;
  e.maxCoeff(&k);
  b.dominant = kNames[k];
  return b;
}

/// The domain's motion over the current physical step: the body from its state at t0 at
/// constant velocity and rate (the same prediction the engine hands over in StepMotion):
/// R(t) = exp([ω_w](t − t0)) R0, d(t) = d0 + V (t − t0), about the CG (the pivot).
struct CfdModel::Motion final : public mcd::PrescribedMotion {
  double t0 = 0.0;
  Eigen::Matrix3d r0 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d d0 = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero(),
                  omega_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d cg_body;
  std::unique_ptr<mcd::MovingDomain> domain;

  void set(const body::RigidBodyState& s, double t) {
    t0 = t;
    r0 = s.quat_world_from_body.normalized().toRotationMatrix();
    d0 = s.pos_world_m - cg_body;  // x_world = R (x_body − cg) + x_cg
    v = s.vel_world_m_s;
    omega_w = r0 * s.omega_body_rad_s;
  }
  [[nodiscard]] mcd::RigidState at(double t) const override {
    const double h = t - t0;
    mcd::RigidState st;
    st.R = mcd::rotation_from_vector(omega_w * h) * r0;
    st.d = d0 + v * h;
    st.v = v;
    st.omega = omega_w;
    return st;
  }
  [[nodiscard]] std::string describe() const override {
    return "rigid body (coupled): constant velocity and rate over each physical step";
  }
};

namespace {
/// CPU seconds since t0 (core::cpu_seconds).
double seconds_since(double t0) { return core::cpu_seconds() - t0; }
}  // namespace

/// The sliding exchange as the solver calls it, timed (CfdStepCost::interfaces_s).
struct CfdModel::TimedExchange final : public flow::FaceExchange {
  flow::FaceExchange* inner = nullptr;
  double* seconds = nullptr;
  void begin_step(double t0_s, double dt_hint_s) override {
    const double t0 = core::cpu_seconds();
    inner->begin_step(t0_s, dt_hint_s);  // the step's overlap pieces (pieces_per_step)
    *seconds += seconds_since(t0);
  }
  void ghost_states(flow::ResidualFields& f) override {
    const double t0 = core::cpu_seconds();
    inner->ghost_states(f);
    *seconds += seconds_since(t0);
  }
  void interface_fluxes(flow::ResidualFields& f) override {
    const double t0 = core::cpu_seconds();
    inner->interface_fluxes(f);
    *seconds += seconds_since(t0);
  }
};

/// A resolved rotor zone's turn relative to the domain over the current physical step, about its
/// hub and axis (reference = body frame): the speed is the quadratic through the motor model's
/// ω(t0), ω(t0 + dt/2), ω(t0 + dt), and the azimuth its exact integral from the engine's ψ(t0),
/// so ψ(t0 + dt) is the engine's Simpson azimuth (simulation.cpp, advance_azimuths).
struct CfdModel::RotorSpin final : public mcd::PrescribedMotion {
  Eigen::Vector3d spin_axis;  ///< σ a (unit): the positive azimuth turns about it
  double t0 = 0.0, dt = 1.0, psi0 = 0.0, w0 = 0.0, wh = 0.0, we = 0.0;

  /// ω(s) = w0 L0 + wh L1 + we L2 (Lagrange on s = 0, ½, 1) and ∫₀^s ω dt' / dt.
  void speed(double t, double& omega, double& turn) const {
    const double x = (t - t0) / dt, x2 = x * x, x3 = x2 * x;
    omega = w0 * (2 * x2 - 3 * x + 1) + wh * 4 * x * (1 - x) + we * x * (2 * x - 1);
    turn = w0 * (2.0 / 3.0 * x3 - 1.5 * x2 + x) + wh * (2 * x2 - 4.0 / 3.0 * x3) +
           we * (2.0 / 3.0 * x3 - 0.5 * x2);
  }
  [[nodiscard]] mcd::RigidState at(double t) const override {
    double omega = 0.0, turn = 0.0;
    speed(t, omega, turn);
    mcd::RigidState st;
    st.R = mcd::rotation_from_vector((psi0 + dt * turn) * spin_axis);
    st.omega = omega * spin_axis;
    return st;
  }
  [[nodiscard]] std::string describe() const override {
    return "resolved rotor (coupled): azimuth integrated from the motor model's speed";
  }
};

CfdModel::CfdModel(std::shared_ptr<const mesh::TetMesh> grid, const config::VehicleConfig& vehicle,
                   const CfdParams& params)
    : grid_(std::move(grid)), params_(params) {
  if (!grid_) throw RuntimeError("CfdModel: no grid");
  const mesh::TetMesh& global = *grid_;
  for (const auto& r : vehicle.rotors) {
    a_.push_back(r.thrust_coeff_N_s2);
    b_.push_back(r.torque_coeff_N_m_s2);
  }
  // Boundaries: the far field is still air, every wall a slip wall (inviscid), the sliding
  // interfaces of resolved rotors exchanged across. The control-model rotors take a grid of the
  // body alone: blade walls and sliding interfaces are refused by name.
  const bool resolved = params_.rotors == CfdRotors::resolved;
  std::vector<flow::BoundaryCondition> bcs(global.boundary_names.size());
  for (std::size_t t = 0; t < global.boundary_names.size(); ++t) {
    const std::string& n = global.boundary_names[t];
    if (starts_with(n, "sliding_")) {
      if (!resolved)
        throw ConfigError(SourceLocation{global.source, 0, 0}, "boundary " + n,
                          fmt::format("boundary '{}': a rotor zone's sliding interface; with "
                                      "rotors: control_model the cfd model takes a grid of the "
                                      "body alone (farfield and wall* boundaries); rotors: "
                                      "resolved turns the rotor zones",
                                      n));
      bcs[t].type = flow::BcType::exchange;
      continue;
    }
    for (const auto& r : vehicle.rotors) {
      if (n == "wall_" + r.name && !resolved) {
        throw ConfigError(SourceLocation{global.source, 0, 0}, "boundary " + n,
                          fmt::format("boundary '{}': blade walls need rotors: resolved; with "
                                      "rotors: control_model the cfd model takes a grid of the "
                                      "body alone (farfield and wall* boundaries)",
                                      n));
      }
    }
    if (n == "farfield") {
      bcs[t].type = flow::BcType::farfield;
      bcs[t].rho = params_.air_density_kg_m3;
      bcs[t].p = params_.air_pressure_Pa;
    } else if (starts_with(n, "wall")) {
      bcs[t].type = flow::BcType::slip_wall;
    } else {
      throw ConfigError(SourceLocation{global.source, 0, 0}, "boundary " + n,
                        fmt::format("boundary '{}' is neither the far field ('farfield') nor a "
                                    "wall ('wall...')",
                                    n));
    }
  }
  integrator_ = std::make_unique<loads::SurfaceIntegrator>(global, vehicle);
  for (const auto& r : vehicle.rotors) {
    rotor_names_.push_back(r.name);
  }
  // The explicit coupling's stable step: the walls' acoustic impedance against the vehicle's
  // mass and inertia (c = sqrt(γ p / ρ) of the still air).
  const double rho_c =
      std::sqrt(flow::SchemeOptions{}.gamma * params_.air_pressure_Pa * params_.air_density_kg_m3);
  bound_ = explicit_step_bound(
      loads::acoustic_impedance(global, integrator_->parts(), vehicle.cg_m, rho_c), vehicle.mass_kg,
      vehicle.inertia_kg_m2);
  surf_ = std::make_unique<loads::SurfaceLoads>();
  flow::SchemeOptions scheme = params_.scheme;  // aero.params.scheme (default MUSCL, Roe + Harten)
  // the limiter's reference length of the whole grid (the solver's own default) unless given,
  // so that every MPI piece uses the same
  if (scheme.venkat_length <= 0) scheme.venkat_length = flow::grid_reference_length(global);
  // Under mpirun: this rank's piece (rank 0 partitions the grid; each rotor zone with its
  // sliding interface stays on one rank), the whole grid dropped once the piece is built
  piece_ = parallel::make_flow_piece(global, scheme, bcs, {});
  wall_faces_ = integrator_->parts().faces;
  if (piece_) {
    if (params_.rotors == CfdRotors::actuator)
      throw ConfigError(SourceLocation{global.source, 0, 0}, "rotors",
                        "rotors: actuator is not distributed over MPI ranks (docs/mpi.md); run "
                        "it in one process, without mpirun");
    map_owned_walls(global);
    std::int32_t owned = 0;
    for (std::int32_t c = 0; c < piece_->mesh().n_cells(); ++c) owned += piece_->owns(c);
    log::get("aero")->info("cfd on {} MPI ranks: rank {} owns {} of the {} cells ({} with halo)",
                           piece_->ranks().size(), piece_->ranks().rank(), owned, global.n_cells(),
                           piece_->mesh().n_cells());
    // `global` is not read after this: the whole grid goes unless the caller holds it
    grid_ = std::shared_ptr<const mesh::TetMesh>(std::shared_ptr<void>(), &piece_->mesh());
  }
  const mesh::TetMesh& m = *grid_;
  motion_ = std::make_unique<Motion>();
  motion_->cg_body = vehicle.cg_m;
  // The domain's motion object lives in motion_; MovingDomain keeps a non-owning shared view.
  std::shared_ptr<const mcd::PrescribedMotion> view(std::shared_ptr<void>(), motion_.get());
  motion_->domain = std::make_unique<mcd::MovingDomain>(m, view, vehicle.cg_m);
  solver_ = std::make_unique<flow::EulerSolver>(m, scheme, piece_ ? piece_->bcs() : bcs);
  solver_->set_motion(motion_->domain.get());
  if (resolved) setup_resolved_rotors(vehicle);
  // the halo exchange first, then this rank's sliding interfaces (if any)
  if (piece_) piece_->attach(*solver_, timed_exchange_.get());
  if (params_.rotors == CfdRotors::actuator) {
    disks_ = std::make_unique<ActuatorDisks>(m, vehicle, params_.actuator);
    solver_->set_source(disks_.get());
  }
  const double rho = params_.air_density_kg_m3, p = params_.air_pressure_Pa;
  solver_->set_primitive([rho, p](const double*, double* w) {
    w[0] = rho;  // still air
    w[1] = w[2] = w[3] = 0.0;
    w[4] = p;
  });
  q_committed_ = solver_->q();
  face_p_.assign(static_cast<std::size_t>(m.n_boundary_faces()), p);
}

void CfdModel::setup_resolved_rotors(const config::VehicleConfig& vehicle) {
  const mesh::TetMesh& m = *grid_;
  std::string missing;
  for (const auto& r : vehicle.rotors) {
    const bool zone = std::find(m.zone_names.begin(), m.zone_names.end(), "domain_" + r.name) !=
                      m.zone_names.end();
    if (!zone || m.boundary_index("sliding_" + r.name + "_rotor") < 0 ||
        m.boundary_index("sliding_" + r.name + "_body") < 0)
      missing += (missing.empty() ? "" : ", ") + r.name;
  }
  if (!missing.empty())
    throw ConfigError(SourceLocation{m.source, 0, 0}, "rotors",
                      fmt::format("rotors: resolved needs every rotor of '{}' as a zone "
                                  "domain_<rotor> with its sliding pair sliding_<rotor>_rotor / "
                                  "sliding_<rotor>_body in the grid; missing for: {}",
                                  vehicle.name, missing));
  // An MPI rank's piece holds the interfaces of some rotors (each whole, docs/mpi.md), or none:
  // its exchange serves those; the other rotors' zones have no cells here.
  const std::vector<mcd::RotorCylinder> all = mcd::rotor_cylinders(vehicle);
  std::vector<mcd::RotorCylinder> here;
  std::vector<int> exchange_index(vehicle.rotors.size(), -1);
  for (std::size_t i = 0; i < vehicle.rotors.size(); ++i)
    if (mcd::holds_rotor_interface(m, vehicle.rotors[i].name, piece_ != nullptr)) {
      exchange_index[i] = static_cast<int>(here.size());
      here.push_back(all[i]);
    }
  if (!here.empty()) {
    exchange_ = std::make_unique<mcd::SlidingExchange>(*solver_, here);
    // The overlap once per flow step at its mid-step azimuths (as `evtolsim flow` does,
    // docs/sliding-mesh.md): SSP-RK3's three stages share it; Crank–Nicolson places the grid
    // once, at the slab's middle, so a physical step computes it once.
    exchange_->pieces_per_step(motion_->domain.get());
    timed_exchange_ = std::make_unique<TimedExchange>();
    timed_exchange_->inner = exchange_.get();
    timed_exchange_->seconds = &cost_.interfaces_s;
    if (!piece_) solver_->set_exchange(timed_exchange_.get());  // a piece: behind the halo's
  }
  for (std::size_t i = 0; i < vehicle.rotors.size(); ++i) {
    const auto& r = vehicle.rotors[i];
    auto spin = std::make_shared<RotorSpin>();
    spin->spin_axis = (r.spin_direction >= 0 ? 1.0 : -1.0) * r.axis.normalized();
    spins_.push_back(spin);
    if (exchange_index[i] < 0) continue;
    const int zone = exchange_->interfaces().rotor_zone(exchange_index[i]);
    motion_->domain->set_zone_motion(zone, spin, r.position_m);
  }
}

CfdModel::~CfdModel() = default;

void CfdModel::evaluate(const AeroInput&, AeroLoads&) {
  throw std::logic_error("aero model 'cfd' is time-accurate: the engine advances it per step");
}

void CfdModel::advance(const StepMotion& m, AeroLoads& out) {
  if (m.dt_s > bound_.dt_max_s && !warned_step_) {
    const std::string why = fmt::format(
        "the physical step {:.6g} s exceeds the explicit coupling's stable bound {:.6g} s on the "
        "grid '{}' (the {} mode: the walls' acoustic impedance against the vehicle's mass and "
        "inertia, docs/coupling.md)",
        m.dt_s, bound_.dt_max_s, grid_->source, bound_.dominant);
    if (params_.step_check == StepCheck::error) throw RuntimeError(why);
    log::get("aero")->warn("{}; going on (aero.params.step_check: warn)", why);
    warned_step_ = true;
  }
  motion_->set(*m.start, m.t0_s);
  for (std::size_t i = 0; i < spins_.size(); ++i) {
    RotorSpin& r = *spins_[i];
    r.t0 = m.t0_s;
    r.dt = m.dt_s;
    r.psi0 = m.rotor_azimuth_start_rad[i];
    r.w0 = m.rotor_omega_start_rad_s[i];
    r.wh = m.rotor_omega_half_rad_s[i];
    r.we = m.rotor_omega_end_rad_s[i];
  }
  solver_->set_time(m.t0_s);
  // The grid where the body is at t0 (also after a restore: the same stable step either way).
  solver_->place_grid(m.t0_s, m.t0_s);
  if (disks_) {
    // Actuator disks: loading from the flow at t0 and the mid-step rotor speed, held over the
    // step (docs/actuator-disk.md); the sources turn with the grid's mid-step attitude.
    DiskPose pose;
    pose.world_from_body_sample = motion_->r0;
    pose.world_from_body_source = motion_->at(m.t0_s + 0.5 * m.dt_s).R;
    pose.cg_velocity_world_m_s = m.start->vel_world_m_s;
    pose.omega_body_rad_s = m.start->omega_body_rad_s;
    disks_->update(solver_->q().data(), pose, m.rotor_omega_half_rad_s);
  }
  // Sub-steps: SSP-RK3 at the stable step of the flow (the physical step is the body's), or
  // one Crank–Nicolson step of the physical step with LU-SGS or rational RK inner iterations
  // (the flow solver's integrators; docs/coupling.md "Flow step").
  const bool cn = params_.flow_step != CfdFlowStep::ssp_rk3;
  const double dt_flow = cn ? m.dt_s : solver_->stable_dt(params_.cfl);
  const int n = std::max(1, static_cast<int>(std::ceil(m.dt_s / dt_flow - 1e-9)));
  flow::TimeOptions to;
  to.integrator = cn ? flow::Integrator::crank_nicolson_rrk : flow::Integrator::ssp_rk3;
  to.inner_solver = params_.flow_step == CfdFlowStep::cn_rrk ? flow::InnerSolver::rrk
                                                             : flow::InnerSolver::lu_sgs;
  to.inner_max = params_.inner_max;
  to.inner_drop = params_.inner_drop;
  to.lusgs_cfl = params_.pseudo_cfl;
  to.freeze_switches_at = params_.freeze_switches_at;
  to.freeze_limiter = params_.freeze_limiter;
  to.krylov_dim = params_.inner_krylov;
  to.krylov_tol = params_.krylov_tol;
  to.krylov_preconditioner = params_.krylov_preconditioner;
  to.dt = m.dt_s / n;
  const double t_flow = core::cpu_seconds();
  const double interfaces_before = cost_.interfaces_s;
  try {
    for (int k = 0; k < n; ++k) {
      const flow::StepInfo info = piece_ ? piece_->step(*solver_, to) : solver_->step(to);
      last_inner_ = info.inner_iterations;
      last_drop_ = info.residual_drop;
      cost_.residual_evaluations += info.residual_evaluations;
    }
    if (cn) {
      cost_.worst_inner_drop = std::max(cost_.worst_inner_drop, last_drop_);
      cost_.inner_sweeps += last_inner_;
      cost_.inner_sweeps_max = std::max<long>(cost_.inner_sweeps_max, last_inner_);
      if (!(last_drop_ < params_.inner_drop) && cost_.inner_unconverged++ == 0)
        log::get("aero")->warn(
            "cfd: the inner residual of the step from t = {:.6f} s dropped to {:.3g} of its first "
            "value in {} sweeps, not below inner_drop {:.3g} (reported once; "
            "docs/actuator-disk.md \"Inner solver\")",
            m.t0_s, last_drop_, last_inner_, params_.inner_drop);
    }
  } catch (const PhysicsError& e) {
    rollback();
    // The last good flow field (the state the step started from, rotor zones at their azimuth
    // then) beside the time series the engine keeps up to the last good step.
    std::string kept;
    if (!params_.out_dir.empty()) {
      const std::filesystem::path file = params_.out_dir / "cfd" / "last_good.vtu";
      try {
        std::filesystem::create_directories(file.parent_path());
        write_flow_vtu(file, m.t0_s);
        kept = fmt::format("; the last good flow field (t = {:.6f} s) is in {}", m.t0_s,
                           file.string());
      } catch (const std::exception& w) {
        kept = fmt::format("; the last good flow field could not be written: {}", w.what());
      }
    }
    throw PhysicsError(
        fmt::format("cfd flow step from t = {:.6f} s failed: {}{}", m.t0_s, e.what(), kept));
  }
  cost_.flow_s += seconds_since(t_flow) - (cost_.interfaces_s - interfaces_before);
  cost_.substeps += n;
  ++cost_.steps;
  last_substeps_ = n;
  const double t_loads = core::cpu_seconds();
  // Wall pressure of the end state: each wall face's owner cell (first-order reconstruction).
  const mesh::TetMesh& g = *grid_;
  const std::vector<double>& q = solver_->q();
  const double gm1 = solver_->scheme().gamma - 1.0;
  for (const std::int32_t b : wall_faces_) {
    const auto c = static_cast<std::size_t>(
        g.face_owner[static_cast<std::size_t>(g.n_interior_faces) + static_cast<std::size_t>(b)]);
    const double* qc = &q[flow::StateLayout::at(static_cast<int>(c), 0)];
    const double ke = 0.5 * (qc[1] * qc[1] + qc[2] * qc[2] + qc[3] * qc[3]) / qc[0];
    face_p_[static_cast<std::size_t>(b)] = gm1 * (qc[4] - ke);  // p = (γ − 1)(e − ½ρ|u|²)
  }
  switch (params_.rotors) {
    case CfdRotors::actuator:
      // The domain moves rigidly: in body axes the walls are where the grid has them.
      integrate_loads(loads::SurfacePlacement::at_rest(g), m.rotor_omega_end_rad_s, out);
      disks_->add_loads(out);  // the disks' loads of the step
      break;
    case CfdRotors::control_model:
      // The domain moves rigidly: in body axes the walls are where the grid has them.
      integrate_loads(loads::SurfacePlacement::at_rest(g), m.rotor_omega_end_rad_s, out);
      // Rotors: the control model at the step's end speed (paper §2.3).
      for (std::size_t i = 0; i < a_.size(); ++i) {
        const double w2 = m.rotor_omega_end_rad_s[i] * m.rotor_omega_end_rad_s[i];
        out.rotor_thrust_N[i] = a_[i] * w2;
        out.rotor_torque_N_m[i] = b_[i] * w2;
      }
      break;
    case CfdRotors::resolved: {
      // The walls where the end state has them: the rotor zones turned to ψ(t0 + dt) relative
      // to the body, so the geometry is the solver's placed one (world frame).
      const double t1 = m.t0_s + m.dt_s;
      solver_->place_grid(t1, t1);
      const flow::FlowGeometry& geo = solver_->geometry();
      const auto off = static_cast<std::size_t>(3 * g.n_interior_faces);
      const auto nb = static_cast<std::size_t>(3 * g.n_boundary_faces());
      loads::SurfacePlacement w;
      w.face_area_m2 = std::span<const double>(geo.face_area() + off, nb);
      w.face_centroid_m = std::span<const double>(geo.face_centroid() + off, nb);
      const mcd::RigidState d = motion_->at(t1);  // x = R (x_b − cg) + cg + d
      w.frame_from_body = d.R;
      w.body_origin_m = motion_->cg_body + d.d - d.R * motion_->cg_body;
      integrate_loads(w, m.rotor_omega_end_rad_s, out);  // thrust and torque from the blades
      break;
    }
  }
  cost_.loads_s += seconds_since(t_loads);
}

void CfdModel::commit(const StepEnd& end) {
  q_committed_ = solver_->q();
  t_committed_ = end.time_s;
  ++step_;
  if (params_.out_dir.empty()) return;
  const double t_out = core::cpu_seconds();
  if (writer()) write_history_row(end.time_s);  // rank 0's loads: every rank flies on them
  if (params_.snapshot_every_steps > 0 && step_ % params_.snapshot_every_steps == 0)
    write_snapshot(end.time_s);
  cost_.output_s += seconds_since(t_out);
}

void CfdModel::write_history_row(double t) {
  const std::filesystem::path file = params_.out_dir / "cfd" / "loads.csv";
  if (!history_) {
    std::filesystem::create_directories(file.parent_path());
    if (history_restored_) {
      // A resumed run: the history is cut back to the checkpoint's length and continued.
      if (!std::filesystem::exists(file) || std::filesystem::file_size(file) < history_bytes_)
        throw RuntimeError(
            fmt::format("the load history {} is shorter than the checkpoint's "
                        "{} bytes: it is not this run's",
                        file.string(), history_bytes_));
      std::filesystem::resize_file(file, history_bytes_);
      history_ = std::make_unique<std::ofstream>(file, std::ios::binary | std::ios::app);
    } else {
      history_ = std::make_unique<std::ofstream>(file, std::ios::binary | std::ios::trunc);
      std::string h =
          "t,body_Fx,body_Fy,body_Fz,body_Mx,body_My,body_Mz,total_Fx,total_Fy,"
          "total_Fz,total_Mx,total_My,total_Mz";
      for (const auto& n : rotor_names_)
        h += fmt::format(",{0}_thrust,{0}_Hx,{0}_Hy,{0}_Hz,{0}_torque,{0}_power,{0}_work", n);
      h += ",flow_substeps,inner_iterations,inner_drop";
      *history_ << h << '\n';
    }
    if (!*history_) throw RuntimeError("cannot write the load history " + file.string());
  }
  const loads::SurfaceLoads& l = *surf_;
  std::string row = fmt::format("{:.9g}", t);
  auto put3 = [&](const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) row += fmt::format(",{:.9g}", v[k]);
  };
  put3(l.body.force_body_N);
  put3(l.body.moment_cg_body_N_m);
  put3(l.total.force_body_N);
  put3(l.total.moment_cg_body_N_m);
  for (const auto& r : l.rotors) {
    row += fmt::format(",{:.9g}", r.thrust_N);
    put3(r.inplane_force_body_N);
    row += fmt::format(",{:.9g},{:.9g},{:.9g}", r.torque_N_m, r.shaft_power_W, r.pressure_work_W);
  }
  // How the step's flow was solved: sub-steps (SSP-RK3), or the Crank–Nicolson step's inner
  // iterations and final residual drop (0 and 1 for explicit sub-steps).
  row += fmt::format(",{},{},{:.4g}", last_substeps_, last_inner_, last_drop_);
  *history_ << row << '\n';
  history_->flush();  // a row per step reaches the file as it comes
}

void CfdModel::write_snapshot(double t) {
  const std::filesystem::path dir = params_.out_dir / "cfd";
  std::string name;
  if (piece_) {  // one piece per rank and the .pvtu naming them (collective)
    const std::vector<double> points = motion_->domain->node_positions(*grid_, t);
    name = "flow/" + piece_->write_fields(dir / "flow", fmt::format("flow_{:08d}", step_),
                                          flow::fields_of(*solver_), &points);
  } else {
    std::filesystem::create_directories(dir / "flow");
    name = fmt::format("flow/flow_{:08d}.vtu", step_);
    write_flow_vtu(dir / name, t);
  }
  snapshots_.emplace_back(t, name);
  if (!writer()) return;
  mesh::PvdSeries pvd(dir / "flow.pvd");
  for (const auto& [ts, file] : snapshots_) pvd.add(ts, file);
}

void CfdModel::write_flow_vtu(const std::filesystem::path& file, double t) const {
  const mesh::TetMesh& g = *grid_;
  // In the body frame, each resolved rotor zone turned to its azimuth about its hub: the zones
  // where the solver has them at t (the rotor spins of the current step).
  const std::vector<double> points = motion_->domain->node_positions(g, t);
  mesh::write_vtu(file, g, flow::fields_of(*solver_), &points);
}

bool CfdModel::writer() const { return !piece_ || piece_->ranks().rank() == 0; }

void CfdModel::map_owned_walls(const mesh::TetMesh& global) {
  // The piece keeps the whole grid's face bits (parallel/subgrid.hpp): an owned cell's wall face
  // is the whole grid's face of the same cell with the same centroid bits.
  const mesh::TetMesh& p = piece_->mesh();
  const auto gi = static_cast<std::size_t>(global.n_interior_faces);
  const auto pi = static_cast<std::size_t>(p.n_interior_faces);
  std::vector<std::int32_t> of_cell(static_cast<std::size_t>(global.n_cells()) + 1, 0);
  const std::vector<std::int32_t>& faces = integrator_->parts().faces;
  for (const std::int32_t b : faces)
    ++of_cell[static_cast<std::size_t>(global.face_owner[gi + static_cast<std::size_t>(b)]) + 1];
  for (std::size_t c = 1; c < of_cell.size(); ++c) of_cell[c] += of_cell[c - 1];
  std::vector<std::int32_t> by_cell(faces.size()), fill(of_cell.begin(), of_cell.end() - 1);
  for (const std::int32_t b : faces)
    by_cell[static_cast<std::size_t>(
        fill[static_cast<std::size_t>(global.face_owner[gi + static_cast<std::size_t>(b)])]++)] = b;
  wall_faces_.clear();
  for (std::int32_t b = 0; b < p.n_boundary_faces(); ++b) {
    const std::size_t f = pi + static_cast<std::size_t>(b);
    const std::int32_t l = p.face_owner[f];
    if (!piece_->owns(l)) continue;  // a halo copy's face: its owner rank sends it
    const auto c = static_cast<std::size_t>(piece_->global_cell()[static_cast<std::size_t>(l)]);
    for (std::int32_t k = of_cell[c]; k < of_cell[c + 1]; ++k) {
      const auto gb = static_cast<std::size_t>(by_cell[static_cast<std::size_t>(k)]);
      if (std::equal(&p.face_centroid[3 * f], &p.face_centroid[3 * f] + 3,
                     &global.face_centroid[3 * (gi + gb)])) {
        wall_faces_.push_back(b);
        wall_global_.push_back(static_cast<std::int32_t>(gb));
      }
    }
  }
  global_boundary_faces_ = global.n_boundary_faces();
  // Every wall face of the whole grid is sent by exactly one rank (checked once, on rank 0).
  const std::vector<double> ones(wall_global_.size(), 1.0);
  const std::vector<double> got =
      piece_->gather_rows(wall_global_, ones, 1, global_boundary_faces_);
  parallel::on_rank0_or_throw(&piece_->ranks(), [&] {
    std::size_t sent = 0;
    for (const std::int32_t b : faces) sent += got[static_cast<std::size_t>(b)] == 1.0;
    if (sent != faces.size())
      throw RuntimeError(
          fmt::format("cfd on MPI ranks: {} of the {} wall faces of '{}' were not "
                      "found on the rank that owns their cell",
                      faces.size() - sent, faces.size(), global.source));
  });
}

void CfdModel::integrate_loads(const loads::SurfacePlacement& where, std::span<const double> omega,
                               AeroLoads& out) {
  const double p_ref = params_.air_pressure_Pa;
  if (!piece_) {
    integrator_->integrate(face_p_, p_ref, where, omega, *surf_);
    integrator_->to_aero_loads(*surf_, out);
    return;
  }
  // Each rank's owned wall faces: pressure, placed area vector and centroid; rank 0 places them
  // among the whole grid's boundary faces and integrates in its face order (the serial bits).
  constexpr int kRow = 7;
  rows_.resize(kRow * wall_faces_.size());
  for (std::size_t i = 0; i < wall_faces_.size(); ++i) {
    const auto b = static_cast<std::size_t>(wall_faces_[i]);
    double* r = &rows_[kRow * i];
    r[0] = face_p_[b];
    for (std::size_t k = 0; k < 3; ++k) {
      r[1 + k] = where.face_area_m2[3 * b + k];
      r[4 + k] = where.face_centroid_m[3 * b + k];
    }
  }
  const std::vector<double> all =
      piece_->gather_rows(wall_global_, rows_, kRow, global_boundary_faces_);
  const std::size_t n = out.rotor_thrust_N.size();
  loads_buf_.assign(2 * n + 6, 0.0);
  if (writer()) {
    const auto nb = static_cast<std::size_t>(global_boundary_faces_);
    global_p_.resize(nb);
    global_area_.resize(3 * nb);
    global_centroid_.resize(3 * nb);
    for (std::size_t b = 0; b < nb; ++b) {
      const double* r = &all[kRow * b];
      global_p_[b] = r[0];
      for (std::size_t k = 0; k < 3; ++k) {
        global_area_[3 * b + k] = r[1 + k];
        global_centroid_[3 * b + k] = r[4 + k];
      }
    }
    loads::SurfacePlacement whole;
    whole.face_area_m2 = global_area_;
    whole.face_centroid_m = global_centroid_;
    whole.frame_from_body = where.frame_from_body;
    whole.body_origin_m = where.body_origin_m;
    integrator_->integrate(global_p_, p_ref, whole, omega, *surf_);
    integrator_->to_aero_loads(*surf_, out);
    std::copy(out.rotor_thrust_N.begin(), out.rotor_thrust_N.end(), loads_buf_.begin());
    std::copy(out.rotor_torque_N_m.begin(), out.rotor_torque_N_m.end(),
              loads_buf_.begin() + static_cast<std::ptrdiff_t>(n));
    for (int k = 0; k < 3; ++k) {
      loads_buf_[2 * n + static_cast<std::size_t>(k)] = out.force_body_N[k];
      loads_buf_[2 * n + 3 + static_cast<std::size_t>(k)] = out.moment_body_N_m[k];
    }
  }
  piece_->ranks().broadcast(loads_buf_);  // every rank flies on rank 0's loads
  std::copy_n(loads_buf_.begin(), n, out.rotor_thrust_N.begin());
  std::copy_n(loads_buf_.begin() + static_cast<std::ptrdiff_t>(n), n, out.rotor_torque_N_m.begin());
  for (int k = 0; k < 3; ++k) {
    out.force_body_N[k] = loads_buf_[2 * n + static_cast<std::size_t>(k)];
    out.moment_body_N_m[k] = loads_buf_[2 * n + 3 + static_cast<std::size_t>(k)];
  }
}

void CfdModel::rollback() {
  solver_->q() = q_committed_;
  solver_->set_time(t_committed_);
}

void CfdModel::save_state(std::vector<std::uint8_t>& out) const {
  record::StateWriter w(out);
  w.text(kBlobMagic);
  w.u64(static_cast<std::uint64_t>(grid_->n_cells()));
  w.text(grid_->source);
  w.f64(t_committed_);
  w.f64s(q_committed_);
  w.u64(static_cast<std::uint64_t>(step_));
  if (history_) history_->flush();
  const std::filesystem::path file = params_.out_dir / "cfd" / "loads.csv";
  w.u64(history_ ? std::filesystem::file_size(file) : history_restored_ ? history_bytes_ : 0);
  w.u64(snapshots_.size());
  for (const auto& [t, name] : snapshots_) {
    w.f64(t);
    w.text(name);
  }
}

void CfdModel::restore_state(std::span<const std::uint8_t> blob) {
  record::StateReader r(blob, "aero state (cfd)");
  if (r.text("magic") != kBlobMagic) throw RuntimeError("the aero state is not a cfd flow state");
  const std::uint64_t cells = r.u64("cells");
  const std::string source = r.text("grid");
  if (cells != static_cast<std::uint64_t>(grid_->n_cells())) {
    throw RuntimeError(
        fmt::format("the cfd flow state is of a grid of {} cells ('{}'); this run's "
                    "grid has {} ('{}')",
                    cells, source, grid_->n_cells(), grid_->source));
  }
  const double t = r.f64("time");
  std::vector<double> q(q_committed_.size());
  r.f64s("flow state", q);
  const auto step = static_cast<std::int64_t>(r.u64("step"));
  const std::uint64_t history_bytes = r.u64("load history bytes");
  const std::uint64_t n_snaps = r.u64("snapshots");
  if (n_snaps > static_cast<std::uint64_t>(step) + 1)
    throw RuntimeError(
        fmt::format("the cfd state lists {} snapshots for {} steps: damaged", n_snaps, step));
  std::vector<std::pair<double, std::string>> snaps(n_snaps);
  for (auto& [ts, name] : snaps) {
    ts = r.f64("snapshot time");
    name = r.text("snapshot file");
  }
  r.finish();
  q_committed_ = std::move(q);
  t_committed_ = t;
  step_ = step;
  history_.reset();
  history_bytes_ = history_bytes;
  history_restored_ = history_bytes > 0;
  snapshots_ = std::move(snaps);
  rollback();  // the solver at the restored state
}

}  // namespace evtol::aero
