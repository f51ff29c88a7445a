#include "evtol/sim/simulation.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <limits>
#include <string>
#include <vector>

#include "evtol/aero/aero_model.hpp"
#include "evtol/body/mixer.hpp"
#include "evtol/body/rotor.hpp"
#include "evtol/core/error.hpp"
#include "evtol/core/log.hpp"
#include "evtol/parallel/ranks.hpp"
#include "evtol/plugin/views.hpp"
#include "evtol/record/checkpoint.hpp"
#include "evtol/sim/vehicle_params.hpp"
#include "route_phases.hpp"
#include "row_recorder.hpp"

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace evtol::sim {
namespace {

using Clock = std::chrono::steady_clock;

int steps_per(double period_s, double dt_s) {
  if (period_s <= 0.0) return 1;
  return std::max(1, static_cast<int>(std::lround(period_s / dt_s)));
}

int default_threads() {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace

struct Simulation::Impl {
  const config::ScenarioConfig scn;  // own copy: the caller's config may go away
  std::unique_ptr<Controller> controller;
  SimulationOptions opt;

  // Vehicle and models.
  std::vector<body::RotorSpec> rotors;
  body::RotorWrench rotor_wrench;
  body::Mixer mixer;
  body::MotorBank motors;
  body::RigidBody rigid;
  std::unique_ptr<aero::AeroModel> aero;
  bool quasi = true;  ///< aero is kQuasiSteady (evaluated per RK4 stage)
  plugin::VehicleInfo vehicle_view;
  std::unique_ptr<plugin::RouteInfo> route_view;
  bool attitude_fixed = false;

  // Time stepping.
  double dt = 1e-3;
  int control_every = 1, record_every = 1;
  double t_end = 60.0;
  long long step_index = 0;
  double time = 0.0;

  // State and scratch (preallocated: the loop allocates nothing).
  body::RigidBodyState state;
  Eigen::Vector3d acc_world = Eigen::Vector3d::Zero();
  std::vector<double> omega_cmd, cmd_buffer;
  // Rotor speeds and accelerations at the three distinct RK4 stage times (0, dt/2, dt) of a step,
  // computed once per step (stage 0's speed is the motor state itself).
  std::vector<double> omega_half, omega_end, omega_dot_0, omega_dot_half, omega_dot_end;
  // Rotor azimuths [rad, in [0, 2π)], each in its own spin sense, integrated from the motor speed
  // (Simpson's rule on the three stage speeds); the time-accurate aero models turn their rotor
  // zones by them. azimuth_prev: at the start of the step (scratch for StepMotion).
  std::vector<double> azimuth, azimuth_prev;
  body::RigidBodyState predicted_end;  ///< scratch: constant-velocity prediction (StepMotion)
  bool loads_at_state = false;  ///< `loads` hold the quasi-steady loads at (state, time, ω)
  aero::AeroLoads loads, held_loads;
  Eigen::Vector3d aero_force_body = Eigen::Vector3d::Zero();
  evtol_state cstate{};
  evtol_command cmd{};
  std::vector<double> omega_dot_now;  // rotor accelerations at the row's time (seat signal)
  // The first mid-step stage's rotor sums and the loads they came from: the second mid-step
  // stage has the same rotor speeds, and where its loads are the same bits (T = Aω²) it reuses
  // them (only the gyroscopic term depends on the stage's body rate).
  body::RotorWrench::Sums mid_sums;
  std::vector<double> mid_thrust, mid_torque;
  bool mid_sums_valid = false;
  Eigen::Vector3d stop_direction = Eigen::Vector3d::Zero();  // stop.on_stopped: initial travel

  RoutePhases route;  ///< route tracking and phases (route_phases.hpp)

  // Outputs.
  record::RunSummary summary;
  RowRecorder recorder;  ///< the time-series rows (row_recorder.hpp)
  bool started = false, finished = false, stopped = false;
  /// The last step ended in a non-physical state: it is not recorded, and the summary ends at
  /// the last good step.
  bool state_bad = false;
  Clock::time_point wall_start;
  double wall_accum = 0.0;  ///< wall time of earlier sessions (a resumed run)

  /// Under mpirun (docs/mpi.md): every rank flies the same body and controller on the same
  /// (reduced, broadcast) loads; rank 0 alone writes the time series, run.json and the
  /// checkpoint folder (one rank_<r>.bin per rank). Null: one process.
  const parallel::Ranks* ranks = parallel::world();
  [[nodiscard]] bool writer() const { return !ranks || ranks->rank() == 0; }

  // Checkpoints (docs/coupling.md): the state after a step, written between steps.
  std::unique_ptr<record::CheckpointStore> checkpoints;
  Clock::time_point last_checkpoint_wall;
  bool resumed = false;              ///< restored from a checkpoint: the record continues
  std::uintmax_t resume_csv_bytes = 0;
  std::size_t resume_csv_rows = 0;
  /// How often run() looks at the clock (progress, checkpoints by time): every step for a
  /// time-accurate model (a step costs far more than the clock), every 256 for quasi-steady.
  long long clock_every = 256;

  void save(std::vector<std::uint8_t>& blob);
  void restore(const record::LoadedCheckpoint& cp);
  std::filesystem::path write_checkpoint();
  void maybe_checkpoint();
  [[nodiscard]] nlohmann::json checkpoint_meta() const;

  Impl(const config::ScenarioConfig& s, std::unique_ptr<Controller> c, SimulationOptions o)
      : scn(s),
        controller(std::move(c)),
        opt(std::move(o)),
        rotors(rotor_specs(s.vehicle)),
        rotor_wrench(rotors, s.vehicle.cg_m),
        mixer(rotors, s.vehicle.cg_m, s.vehicle.file.string()),
        motors(rotors),
        rigid(body::RigidBodyParams{s.vehicle.mass_kg, s.vehicle.inertia_kg_m2,
                                    kStandardGravity_m_s2}),
        aero(opt.aero_factory ? opt.aero_factory(s.aero, aero_context(s, opt))
                              : aero::make_aero_model(s.aero, aero_context(s, opt))),
        vehicle_view(s.vehicle, kStandardGravity_m_s2),
        route(s),
        recorder(thrust_coeffs(rotors), s.vehicle.seat_position_given
                                            ? Eigen::Vector3d(s.vehicle.seat_position_m - s.vehicle.cg_m)
                                            : Eigen::Vector3d::Zero(),
                 kStandardGravity_m_s2, opt.extra_sink) {
    if (!controller) throw RuntimeError("Simulation: no controller given");
    if (!aero) throw RuntimeError("Simulation: the aero factory made no model");
    const std::size_t n = rotors.size();
    omega_dot_now.assign(n, 0.0);
    mid_thrust.assign(n, 0.0);
    mid_torque.assign(n, 0.0);
    if (s.stop.on_stopped) stop_direction = s.initial.vel_world_m_s.normalized();
    const SourceLocation at{s.file.string(), 0, 0};
    dt = s.time.dt_s;
    if (!(dt > 0.0) || !std::isfinite(dt)) throw ConfigError(at, "time.dt_s", "must be > 0");
    if (s.time.control_dt_s < 0.0) throw ConfigError(at, "time.control_dt_s", "must be >= 0");
    control_every = steps_per(s.time.control_dt_s, dt);
    record_every = steps_per(s.time.record_dt_s, dt);
    t_end = s.time.t_end_s;
    if (!(t_end > 0.0)) throw ConfigError(at, "time.t_end_s", "must be > 0");
    if (s.time.control_dt_s > 0.0 &&
        std::abs(control_every * dt - s.time.control_dt_s) > 1e-9 * s.time.control_dt_s) {
      log::get("sim")->warn("time.control_dt_s = {} s is not a multiple of dt_s = {} s; using {} s",
                            s.time.control_dt_s, dt, control_every * dt);
    }
    attitude_fixed = s.constraint.type == "fixed_attitude";
    motors.prepare(dt);

    for (auto* v : {&omega_half, &omega_end, &omega_dot_0, &omega_dot_half, &omega_dot_end,
                    &azimuth, &azimuth_prev})
      v->assign(n, 0.0);
    quasi = aero->coupling() == aero::Coupling::kQuasiSteady;
    omega_cmd.assign(n, 0.0);
    cmd_buffer.assign(n, 0.0);
    loads.resize(n);
    held_loads.resize(n);

    // Initial state.
    state.pos_world_m = s.initial.pos_world_m;
    state.vel_world_m_s = s.initial.vel_world_m_s;
    state.quat_world_from_body = body::rpy_to_quat(attitude_fixed ? s.constraint.attitude_rpy_rad
                                                                  : s.initial.attitude_rpy_rad);
    state.omega_body_rad_s = attitude_fixed ? Eigen::Vector3d::Zero() : s.initial.omega_body_rad_s;
    if (s.initial.rotors_at_hover) {
      // Trimmed hover: the allocation of (m g, 0, 0, 0), so a vehicle whose nominal hover speed
      // does not balance its weight exactly (or whose CG is offset) still starts in equilibrium.
      const Eigen::Vector4d u(s.vehicle.mass_kg * kStandardGravity_m_s2, 0.0, 0.0, 0.0);
      mixer.mix(u, omega_cmd);
    } else {
      for (std::size_t i = 0; i < n; ++i) omega_cmd[i] = rotors[i].omega_min_rad_s;
    }
    motors.set_omega(omega_cmd);
    motors.set_command(omega_cmd);
    std::copy(motors.command().begin(), motors.command().end(), omega_cmd.begin());

    if (route.has_route()) route_view = std::make_unique<plugin::RouteInfo>(*s.route);

    cmd.struct_size = sizeof(evtol_command);
    cmd.rotor_count = n;
    cmd.rotor_omega_cmd_rad_s = cmd_buffer.data();
    cmd.active_waypoint = route_view ? 1 : -1;
    for (int k = 0; k < 3; ++k) cmd.target_world_m[k] = state.pos_world_m[k];

    summary.vehicle = s.vehicle.name;
    summary.controller = controller->name();
    summary.scenario = s.name;
    summary.aero_model = std::string(aero->type());

    summary.phases.reserve(2 * route.waypoints.size() + 4);

    // Loads and acceleration at t = 0 (for the controller's first state and the first row).
    evaluate_end_of_step();
    motors.trim(loads.rotor_torque_N_m);  // PI speed loops start in equilibrium with their load
    fill_controller_state();
    controller->reset(cstate, route_view ? route_view->c_info() : nullptr);
    route.update_phase(state, time, summary);

    if (!quasi) clock_every = 1;
    if (!opt.checkpoint.dir.empty()) {
      checkpoints = std::make_unique<record::CheckpointStore>(opt.checkpoint.dir, opt.checkpoint.keep);
    }
    if (!opt.resume_from.empty()) {
      // rank 0 reads and verifies it and sends each rank its file; a rank that refuses its
      // file stops every rank with its message
      const record::LoadedCheckpoint cp =
          parallel::read_rank_checkpoint(ranks, [&] { return opt.resume_from; }, {});
      parallel::on_every_rank_or_throw(ranks, [&] { restore(cp); });
    }
  }

  static std::vector<double> thrust_coeffs(const std::vector<body::RotorSpec>& rotors) {
    std::vector<double> a;
    for (const auto& r : rotors) a.push_back(r.thrust_coeff_N_s2);
    return a;
  }

  static aero::AeroContext aero_context(const config::ScenarioConfig& s,
                                        const SimulationOptions& o) {
    aero::AeroContext c;
    c.vehicle = &s.vehicle;
    c.scenario_file = s.file;
    c.out_dir = o.out_dir;
    c.threads = o.threads > 0 ? o.threads : default_threads();
    c.dt_s = s.time.dt_s;
    return c;
  }

  // ------------------------------------------------------------------ loads
  /// Body-axes wrench of rotors + aero for stage state `s` at rotor speeds/accelerations given.
  body::Wrench wrench_from(const body::RigidBodyState& s, const aero::AeroLoads& l,
                           std::span<const double> omega, std::span<const double> omega_dot) const {
    return add_aero(rotor_wrench(s.omega_body_rad_s, l.rotor_thrust_N, l.rotor_torque_N_m, omega,
                                 omega_dot),
                    l);
  }
  static body::Wrench add_aero(body::Wrench w, const aero::AeroLoads& l) {
    w.force_body_N += l.force_body_N;
    w.moment_body_N_m += l.moment_body_N_m;
    return w;
  }
  /// wrench_from() for a mid-step RK4 stage (rotor speeds omega_half): the second such stage
  /// reuses the first one's rotor sums when its rotor loads are bitwise the same.
  body::Wrench mid_stage_wrench(const body::RigidBodyState& s, const aero::AeroLoads& l) {
    const std::size_t bytes = mid_thrust.size() * sizeof(double);
    const bool same = mid_sums_valid &&
                      std::memcmp(l.rotor_thrust_N.data(), mid_thrust.data(), bytes) == 0 &&
                      std::memcmp(l.rotor_torque_N_m.data(), mid_torque.data(), bytes) == 0;
    if (!same) {
      mid_sums =
          rotor_wrench.sums(l.rotor_thrust_N, l.rotor_torque_N_m, omega_half, omega_dot_half);
      std::copy(l.rotor_thrust_N.begin(), l.rotor_thrust_N.end(), mid_thrust.begin());
      std::copy(l.rotor_torque_N_m.begin(), l.rotor_torque_N_m.end(), mid_torque.begin());
      mid_sums_valid = true;
    }
    return add_aero(body::RotorWrench::wrench(s.omega_body_rad_s, mid_sums), l);
  }

  aero::AeroInput aero_input(const body::RigidBodyState& s, double t,
                             std::span<const double> omega) const {
    aero::AeroInput in;
    in.time_s = t;
    in.dt_s = dt;
    in.state = &s;
    in.rotor_omega_rad_s = omega;
    return in;
  }

  /// Loads and kinematic acceleration at the current (end-of-step) state. For models that
  /// advance their own state, the loads held over the last step are reported. Quasi-steady loads
  /// computed here are those of the next step's first RK4 stage (same state, time and ω: the
  /// model is a pure function of them), so that stage reuses them.
  void evaluate_end_of_step() {
    const std::span<const double> omega = motors.omega();
    if (quasi) {
      aero->evaluate(aero_input(state, time, omega), loads);
      loads_at_state = true;
    } else {
      copy_loads(held_loads, loads);
    }
    const Eigen::Vector3d force_body = rotor_wrench.force_body_N(loads.rotor_thrust_N) + loads.force_body_N;
    acc_world = rigid.acc_world_m_s2(state, force_body);  // the moment plays no part here
    if (held_at(time)) acc_world.setZero();               // constraint: held — at rest
    aero_force_body = loads.force_body_N;
  }

  static void copy_loads(const aero::AeroLoads& from, aero::AeroLoads& to) {
    std::copy(from.rotor_thrust_N.begin(), from.rotor_thrust_N.end(), to.rotor_thrust_N.begin());
    std::copy(from.rotor_torque_N_m.begin(), from.rotor_torque_N_m.end(),
              to.rotor_torque_N_m.begin());
    to.force_body_N = from.force_body_N;
    to.moment_body_N_m = from.moment_body_N_m;
  }

  void fill_controller_state() {
    cstate.struct_size = sizeof(evtol_state);
    cstate.time_s = time;
    const Eigen::Quaterniond& q = state.quat_world_from_body;
    for (int k = 0; k < 3; ++k) {
      cstate.pos_world_m[k] = state.pos_world_m[k];
      cstate.vel_world_m_s[k] = state.vel_world_m_s[k];
      cstate.acc_world_m_s2[k] = acc_world[k];
      cstate.omega_body_rad_s[k] = state.omega_body_rad_s[k];
    }
    cstate.quat_world_from_body[0] = q.w();
    cstate.quat_world_from_body[1] = q.x();
    cstate.quat_world_from_body[2] = q.y();
    cstate.quat_world_from_body[3] = q.z();
    cstate.rotor_count = rotors.size();
    cstate.rotor_omega_rad_s = motors.omega().data();
  }

  // ------------------------------------------------------------------ control
  /// constraint: held — the body at rest at its initial pose until constraint.release_s.
  [[nodiscard]] bool held_at(double t) const {
    return scn.constraint.type == "held" && t < scn.constraint.release_s - 0.5 * dt;
  }

  /// While held: the rotor commands ramp linearly from ω_min to ω_hover over rotor_ramp_s.
  void hold_command() {
    const double ramp = scn.constraint.rotor_ramp_s;
    const double f = ramp > 0.0 ? std::min(1.0, time / ramp) : 1.0;
    for (std::size_t i = 0; i < rotors.size(); ++i) {
      const auto& r = scn.vehicle.rotors[i];
      omega_cmd[i] = r.omega_min_rad_s + f * (r.omega_hover_rad_s - r.omega_min_rad_s);
    }
    motors.set_command(omega_cmd);
    std::copy(motors.command().begin(), motors.command().end(), omega_cmd.begin());
  }

  void control() {
    fill_controller_state();
    cmd.struct_size = sizeof(evtol_command);
    cmd.rotor_count = rotors.size();
    cmd.rotor_omega_cmd_rad_s = cmd_buffer.data();
    controller->update(cstate, route_view ? route_view->c_info() : nullptr, control_every * dt, cmd);
    if (cmd.mode == EVTOL_CMD_ROTOR_SPEEDS) {
      for (std::size_t i = 0; i < rotors.size(); ++i) {
        if (!std::isfinite(cmd_buffer[i])) fail("controller returned a non-finite rotor speed");
      }
      motors.set_command(cmd_buffer);
      const auto c = motors.command();
      for (std::size_t i = 0; i < rotors.size(); ++i) {
        if (c[i] != cmd_buffer[i]) {
          ++summary.saturation_steps;
          break;
        }
      }
    } else if (cmd.mode == EVTOL_CMD_WRENCH) {
      Eigen::Vector4d u(cmd.thrust_N, cmd.moment_body_N_m[0], cmd.moment_body_N_m[1],
                        cmd.moment_body_N_m[2]);
      if (!u.allFinite()) fail("controller returned a non-finite thrust or moment");
      // fixed_attitude: the attitude is prescribed, the controller's moments are ignored.
      if (attitude_fixed) u.tail<3>().setZero();
      const body::MixResult r = mixer.mix(u, omega_cmd);
      if (r.saturated) ++summary.saturation_steps;
      motors.set_command(omega_cmd);
    } else {
      fail(fmt::format("controller returned an unknown command mode {}", static_cast<int>(cmd.mode)));
    }
    std::copy(motors.command().begin(), motors.command().end(), omega_cmd.begin());
  }

  // ------------------------------------------------------------------ record
  void record_row() {
    if (!recorder.active()) return;  // nothing records the row
    const Eigen::Vector3d& r_seat = recorder.seat_from_cg_body_m();
    Eigen::Vector3d omega_dot_body;
    const bool seat_rotates = !attitude_fixed && !r_seat.isZero();
    if (seat_rotates) {
      motors.omega_dot_at(0.0, omega_dot_now);
      const body::Wrench wr = wrench_from(state, loads, motors.omega(), omega_dot_now);
      omega_dot_body = rigid.omega_dot_body_rad_s2(state, wr.moment_body_N_m);
    }
    RowInputs in;
    in.time_s = time;
    in.state = &state;
    in.acc_world_m_s2 = &acc_world;
    in.aero_force_body_N = &aero_force_body;
    in.target_world_m = cmd.target_world_m;
    in.omega_dot_body_rad_s2 = seat_rotates ? &omega_dot_body : nullptr;
    in.omega_rad_s = motors.omega();
    in.omega_cmd_rad_s = omega_cmd;
    in.rotor_thrust_N = loads.rotor_thrust_N;
    in.rotor_torque_N_m = loads.rotor_torque_N_m;
    recorder.write(in, route.phase);
  }

  void start() {
    started = true;
    wall_start = Clock::now();
    last_checkpoint_wall = wall_start;
    std::unique_ptr<record::CsvTimeSeriesWriter> csv;
    if (writer() && !opt.out_dir.empty() && opt.write_timeseries && scn.output.timeseries) {
      // Checked every 16 rows (every row for a flow model, whose rows cost seconds each, so a
      // stopped run's series keeps up with its loads): written when 0.5 s of wall time has
      // passed (a slow run's rows reach the disk as they come) or 1 MB is buffered (a fast run
      // writes in large blocks).
      csv = std::make_unique<record::CsvTimeSeriesWriter>(
          opt.out_dir / "timeseries.csv", quasi ? 16 : 1, scn.output.timeseries_digits, 0.5);
    }
    recorder.begin(std::move(csv), resumed, resume_csv_bytes, resume_csv_rows);
    if (!resumed) record_row();  // t = 0
  }

  [[noreturn]] void fail(const std::string& what) const {
    const Eigen::Vector3d rpy = body::quat_to_rpy(state.quat_world_from_body);
    throw PhysicsError(fmt::format(
        "simulation diverged at t = {:.6f} s (step {}): {}; state: pos_world_m = [{:.6g}, {:.6g}, "
        "{:.6g}], vel_world_m_s = [{:.6g}, {:.6g}, {:.6g}], attitude_rpy_rad = [{:.6g}, {:.6g}, "
        "{:.6g}], omega_body_rad_s = [{:.6g}, {:.6g}, {:.6g}]",
        time, step_index, what, state.pos_world_m.x(), state.pos_world_m.y(), state.pos_world_m.z(),
        state.vel_world_m_s.x(), state.vel_world_m_s.y(), state.vel_world_m_s.z(), rpy.x(), rpy.y(),
        rpy.z(), state.omega_body_rad_s.x(), state.omega_body_rad_s.y(),
        state.omega_body_rad_s.z()));
  }

  /// After the body step: a non-physical state stops the run (the state is kept out of the
  /// record, a time-accurate model is rolled back to the last accepted step).
  void check_state() {
    const bool finite = state.pos_world_m.allFinite() && state.vel_world_m_s.allFinite() &&
                        state.quat_world_from_body.coeffs().allFinite() &&
                        state.omega_body_rad_s.allFinite() && acc_world.allFinite();
    const bool too_fast = finite && state.vel_world_m_s.norm() > opt.divergence_speed_m_s;
    const bool spinning = finite && state.omega_body_rad_s.norm() > 1e3;
    if (finite && !too_fast && !spinning) return;
    state_bad = true;
    if (!quasi) aero->rollback();
    if (!finite) {
      const std::string why = nonfinite_loads(quasi ? loads : held_loads);
      fail(why.empty() ? std::string("non-finite state (NaN or Inf)")
                       : fmt::format("non-finite state (NaN or Inf): aero model '{}' returned {}",
                                     aero->type(), why));
    }
    if (too_fast) {
      fail(fmt::format("speed above the divergence limit of {} m/s", opt.divergence_speed_m_s));
    }
    fail("body rate above 1000 rad/s");
  }

  /// ψ(t + dt) = ψ(t) + ∫ω dt, Simpson's rule on the stage speeds (exact to O(dt⁵ ω⁗) for the
  /// motor lag's exponential), wrapped to [0, 2π).
  void advance_azimuths(std::span<const double> omega_0) {
    constexpr double kTwoPi = 6.283185307179586;
    for (std::size_t i = 0; i < azimuth.size(); ++i) {
      azimuth_prev[i] = azimuth[i];
      double a = azimuth[i] + dt / 6.0 * (omega_0[i] + 4.0 * omega_half[i] + omega_end[i]);
      while (a >= kTwoPi) a -= kTwoPi;  // a step turns a rotor by far less than 2π: no fmod
      while (a < 0.0) a += kTwoPi;
      azimuth[i] = a;
    }
  }

  /// A time-accurate model's step: its motion (the body at constant velocity and rate from the
  /// step's start, the rotors at their motor speeds), then its loads held over the body step.
  void advance_aero(std::span<const double> omega_0) {
    predicted_end = state;
    predicted_end.pos_world_m = state.pos_world_m + dt * state.vel_world_m_s;
    if (!attitude_fixed) {
      const double rate = state.omega_body_rad_s.norm();
      if (rate > 0.0) {  // q(t + dt) = q ⊗ exp(Ω dt / 2), Ω constant in body axes
        predicted_end.quat_world_from_body =
            (state.quat_world_from_body *
             Eigen::Quaterniond(Eigen::AngleAxisd(rate * dt, state.omega_body_rad_s / rate)))
                .normalized();
      }
    }
    aero::StepMotion m;
    m.t0_s = time;
    m.dt_s = dt;
    m.start = &state;
    m.predicted_end = &predicted_end;
    m.rotor_omega_start_rad_s = omega_0;
    m.rotor_omega_half_rad_s = omega_half;
    m.rotor_omega_end_rad_s = omega_end;
    m.rotor_azimuth_start_rad = azimuth_prev;
    m.rotor_azimuth_end_rad = azimuth;
    aero->advance(m, held_loads);
    if (const std::string bad = nonfinite_loads(held_loads); !bad.empty()) {
      aero->rollback();
      fail(fmt::format("aero model '{}' returned {}", aero->type(), bad));
    }
  }

  /// Which load is not finite ("" if all are), for the failure message.
  std::string nonfinite_loads(const aero::AeroLoads& l) const {
    for (std::size_t i = 0; i < rotors.size(); ++i) {
      if (!std::isfinite(l.rotor_thrust_N[i]) || !std::isfinite(l.rotor_torque_N_m[i])) {
        return fmt::format("a non-finite thrust or torque for rotor {} ('{}')", i + 1,
                           scn.vehicle.rotors[i].name);
      }
    }
    if (!l.force_body_N.allFinite()) return "a non-finite body force";
    if (!l.moment_body_N_m.allFinite()) return "a non-finite body moment";
    return {};
  }

  // ------------------------------------------------------------------ one step
  bool step() {
    if (stopped) return false;
    if (!started) start();
    const bool held_step = held_at(time);
    if (step_index % control_every == 0) {
      if (held_step) {
        hold_command();
      } else {
        // constraint: held — released at this control step: the controller starts afresh from
        // the state it is released in (it was not called while held: nothing wound up).
        if (held_at(time - control_every * dt)) {
          fill_controller_state();
          controller->reset(cstate, route_view ? route_view->c_info() : nullptr);
        }
        control();
      }
    }

    const std::span<const double> omega_0 = motors.omega();
    motors.set_load_torque(loads.rotor_torque_N_m);  // the motors' load over this step
    motors.stage_values(omega_half, omega_end, omega_dot_0, omega_dot_half, omega_dot_end);
    mid_sums_valid = false;  // omega_half changed
    advance_azimuths(omega_0);
    if (!quasi) advance_aero(omega_0);
    // RK4 calls this at h = 0, dt/2, dt/2, dt (body::rk4_step).
    auto wrench_at = [&](double h, const body::RigidBodyState& s) {
      const bool first = h == 0.0, last = h == dt;
      const std::span<const double> om = first ? omega_0 : last ? std::span<const double>(omega_end)
                                                                : std::span<const double>(omega_half);
      const std::span<const double> om_dot =
          first ? omega_dot_0 : last ? omega_dot_end : omega_dot_half;
      const bool mid = !first && !last;
      const aero::AeroLoads& l = quasi ? loads : held_loads;
      if (quasi && !(first && loads_at_state)) aero->evaluate(aero_input(s, time + h, om), loads);
      loads_at_state = false;  // `loads` now belong to a stage state
      return mid ? mid_stage_wrench(s, l) : wrench_from(s, l, om, om_dot);
    };
    if (!held_step) state = body::rk4_step(rigid, state, dt, wrench_at, attitude_fixed);
    motors.advance(dt);
    ++step_index;
    time = static_cast<double>(step_index) * dt;  // no accumulated round-off in t
    evaluate_end_of_step();
    check_state();
    aero->commit(aero::StepEnd{time, &state, motors.omega(), azimuth});
    route.track(state, time, cmd.active_waypoint, cmd.route_complete, summary);
    route.update_phase(state, time, summary);
    if (step_index % record_every == 0) record_row();
    if (opt.on_step) {
      opt.on_step(
          StepView{time, state, acc_world, motors.omega(), omega_cmd,
                   Eigen::Vector3d(cmd.accel_target_world_m_s2[0], cmd.accel_target_world_m_s2[1],
                                   cmd.accel_target_world_m_s2[2]),
                   route.phase});
    }
    const bool settle_done = route.route_complete && scn.stop.on_route_complete &&
                             time >= route.t_route_complete + scn.stop.settle_time_s - 0.5 * dt;
    if (settle_done) {
      summary.stop_reason = "route_complete";
      stopped = true;
    } else if (scn.stop.on_stopped &&
               state.vel_world_m_s.dot(stop_direction) <= scn.stop.stopped_speed_m_s) {
      summary.stop_reason = "vehicle_stopped";  // stop.on_stopped (braking maneuvers)
      stopped = true;
    } else if (time >= t_end - 0.5 * dt) {
      summary.stop_reason = "time_limit";
      stopped = true;
    }
    if (checkpoints && !stopped) maybe_checkpoint();  // never at the final step: nothing to resume
    return !stopped;
  }

  void finish() {
    if (finished) return;
    finished = true;
    if (!started) start();
    // The final state is always recorded, unless it is the non-physical one a failure stopped at.
    if (step_index % record_every != 0 && !state_bad) record_row();
    recorder.end();
    summary.duration_s = state_bad ? time - dt : time;
    summary.steps = state_bad ? step_index - 1 : step_index;
    summary.completed = route_view ? route.route_complete : summary.stop_reason == "time_limit";
    if (summary.stop_reason.empty()) summary.stop_reason = "stopped";
    if (route_view) {
      summary.final_position_error_m = (state.pos_world_m - route.waypoints.back()).norm();
    }
    if (!summary.phases.empty()) summary.phases.back().t_end_s = time;
    summary.wall_time_s =
        wall_accum + std::chrono::duration<double>(Clock::now() - wall_start).count();
    summary.real_time_factor =
        summary.wall_time_s > 0.0 ? summary.duration_s / summary.wall_time_s : 0.0;
    if (writer() && !opt.out_dir.empty()) record::write_run_json(opt.out_dir / "run.json", summary);
  }
};

// ------------------------------------------------------------------ checkpoints
namespace {
constexpr const char* kRunStateMagic = "evtolsim-run-state";
constexpr std::uint64_t kRunStateVersion = 2;  // 2: the motors' speed-loop integrals
constexpr std::uintmax_t kTailBytes = 1 << 16;  ///< the series' last bytes a checkpoint hashes

void put3(record::StateWriter& w, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) w.f64(v[k]);
}
Eigen::Vector3d get3(record::StateReader& r, const char* field) {
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = r.f64(field);
  return v;
}
void put_loads(record::StateWriter& w, const aero::AeroLoads& l) {
  w.f64s(l.rotor_thrust_N);
  w.f64s(l.rotor_torque_N_m);
  put3(w, l.force_body_N);
  put3(w, l.moment_body_N_m);
}
void get_loads(record::StateReader& r, aero::AeroLoads& l) {
  r.f64s("rotor thrusts", l.rotor_thrust_N);
  r.f64s("rotor torques", l.rotor_torque_N_m);
  l.force_body_N = get3(r, "aero body force");
  l.moment_body_N_m = get3(r, "aero body moment");
}
}  // namespace

nlohmann::json Simulation::Impl::checkpoint_meta() const {
  return {{"scenario", scn.name},
          {"vehicle", scn.vehicle.name},
          {"controller", controller->name()},
          {"aero_model", std::string(aero->type())},
          {"rotor_count", rotors.size()},
          {"dt_s", dt},
          {"fingerprint", opt.checkpoint.fingerprint},
          {"checkpoint_every_steps", opt.checkpoint.every_steps},
          {"checkpoint_every_wall_s", opt.checkpoint.every_wall_s}};
}

void Simulation::Impl::save(std::vector<std::uint8_t>& blob) {
  record::StateWriter w(blob);
  w.text(kRunStateMagic);
  w.u64(kRunStateVersion);
  w.i64(step_index);
  w.f64(time);
  // Body.
  put3(w, state.pos_world_m);
  put3(w, state.vel_world_m_s);
  const Eigen::Quaterniond& q = state.quat_world_from_body;
  for (const double c : {q.w(), q.x(), q.y(), q.z()}) w.f64(c);
  put3(w, state.omega_body_rad_s);
  put3(w, acc_world);
  // Motors, rotor azimuths, commands.
  w.f64s(motors.omega());
  w.f64s(motors.command());
  w.f64s(motors.integral());
  w.f64s(azimuth);
  w.f64s(omega_cmd);
  w.f64s(cmd_buffer);
  // The loads the next step and the record use.
  put_loads(w, loads);
  put_loads(w, held_loads);
  w.u64(loads_at_state ? 1 : 0);
  put3(w, aero_force_body);
  // The last control command with its telemetry.
  w.i64(static_cast<std::int64_t>(cmd.mode));
  w.f64(cmd.thrust_N);
  for (int k = 0; k < 3; ++k) {
    w.f64(cmd.moment_body_N_m[k]);
    w.f64(cmd.target_world_m[k]);
    w.f64(cmd.accel_target_world_m_s2[k]);
    w.f64(cmd.attitude_target_rpy_rad[k]);
  }
  w.i64(cmd.active_waypoint);
  w.i64(cmd.route_complete);
  // Route tracking and phases.
  w.i64(route.active_wp);
  w.u64(route.route_complete ? 1 : 0);
  w.f64(route.t_route_complete);
  w.text(route.phase);
  w.u64(route.in_deceleration ? 1 : 0);
  w.i64(route.forward_wp);
  w.f64(route.peak_along_speed);
  // Summary so far.
  w.u64(summary.phases.size());
  for (const auto& ph : summary.phases) {
    w.text(ph.name);
    w.f64(ph.t_start_s);
    w.f64(ph.t_end_s);
  }
  w.f64(summary.max_cross_track_m);
  w.f64(summary.max_altitude_overshoot_m);
  w.i64(summary.saturation_steps);
  w.f64(wall_accum + std::chrono::duration<double>(Clock::now() - wall_start).count());
  // Recorder position: synced bytes and rows, and a hash of the last block.
  if (record::CsvTimeSeriesWriter* csv = recorder.csv()) {
    const std::uintmax_t bytes = csv->sync();
    const std::uintmax_t from = bytes > kTailBytes ? bytes - kTailBytes : 0;
    w.u64(1);
    w.u64(bytes);
    w.u64(csv->rows_written());
    w.u64(record::file_range_fnv1a64(csv->path(), from, bytes));
  } else {
    w.u64(0);
  }
  // Plugin and model state.
  w.bytes(controller->save_state());
  std::vector<std::uint8_t> aero_blob;
  aero->save_state(aero_blob);
  w.bytes(aero_blob);
}

void Simulation::Impl::restore(const record::LoadedCheckpoint& cp) {
  const std::string where = "'" + cp.dir.string() + "'";
  auto refuse = [&](const std::string& why) {
    return RuntimeError(fmt::format("cannot resume from checkpoint {}: {}", where, why));
  };
  // The setup must be the one the checkpoint was written by.
  const nlohmann::json mine = checkpoint_meta();
  for (const char* key : {"vehicle", "controller", "aero_model", "rotor_count", "dt_s"}) {
    if (!cp.meta.contains(key) || cp.meta[key] != mine[key]) {
      throw refuse(fmt::format("it was written with {} = {}, this run has {} (a checkpoint "
                               "continues the setup it was written with)",
                               key, cp.meta.contains(key) ? cp.meta[key].dump() : "(none)",
                               mine[key].dump()));
    }
  }
  if (cp.files.size() != 1) {
    throw refuse(fmt::format("it has {} rank files; this run is one process (rank_0.bin)",
                             cp.files.size()));
  }
  record::StateReader r(cp.files[0].bytes, where + " " + cp.files[0].name);
  if (r.text("magic") != kRunStateMagic) throw refuse("rank_0.bin is not a run state");
  if (const auto v = r.u64("version"); v != kRunStateVersion) {
    throw refuse(fmt::format("run-state version {} (this evtolsim reads {})", v, kRunStateVersion));
  }
  // Read everything into locals first: a bad checkpoint changes nothing.
  const long long k = r.i64("step");
  const double t = r.f64("time");
  if (k != cp.step || t != static_cast<double>(k) * dt) {
    throw refuse(fmt::format("rank_0.bin is at step {} (t = {} s), the manifest says step {}", k, t,
                             cp.step));
  }
  body::RigidBodyState st;
  st.pos_world_m = get3(r, "position");
  st.vel_world_m_s = get3(r, "velocity");
  const double qw = r.f64("attitude"), qx = r.f64("attitude"), qy = r.f64("attitude"),
               qz = r.f64("attitude");
  st.quat_world_from_body = Eigen::Quaterniond(qw, qx, qy, qz);
  st.omega_body_rad_s = get3(r, "body rate");
  const Eigen::Vector3d acc = get3(r, "acceleration");
  const std::size_t n = rotors.size();
  std::vector<double> m_omega(n), m_cmd(n), m_int(n), az(n), o_cmd(n), c_buf(n);
  r.f64s("motor speeds", m_omega);
  r.f64s("motor commands", m_cmd);
  r.f64s("motor speed-loop integrals", m_int);
  r.f64s("rotor azimuths", az);
  r.f64s("rotor speed commands", o_cmd);
  r.f64s("controller rotor buffer", c_buf);
  aero::AeroLoads l, hl;
  l.resize(n);
  hl.resize(n);
  get_loads(r, l);
  get_loads(r, hl);
  const bool l_at_state = r.u64("loads flag") != 0;
  const Eigen::Vector3d f_aero = get3(r, "aero force");
  evtol_command c = cmd;
  c.mode = static_cast<evtol_command_mode>(r.i64("command mode"));
  c.thrust_N = r.f64("command thrust");
  for (int j = 0; j < 3; ++j) {
    c.moment_body_N_m[j] = r.f64("command moment");
    c.target_world_m[j] = r.f64("command target");
    c.accel_target_world_m_s2[j] = r.f64("command acceleration target");
    c.attitude_target_rpy_rad[j] = r.f64("command attitude target");
  }
  c.active_waypoint = static_cast<int>(r.i64("active waypoint"));
  c.route_complete = static_cast<int>(r.i64("route complete"));
  const int a_wp = static_cast<int>(r.i64("tracked waypoint"));
  const bool r_complete = r.u64("route complete flag") != 0;
  const double t_complete = r.f64("route complete time");
  const std::string ph = r.text("phase");
  const bool in_dec = r.u64("deceleration flag") != 0;
  const int f_wp = static_cast<int>(r.i64("forward waypoint"));
  const double peak = r.f64("peak along-track speed");
  record::RunSummary sum = summary;
  sum.phases.clear();
  const std::uint64_t n_phases = r.u64("phase count");
  for (std::uint64_t j = 0; j < n_phases; ++j) {
    record::PhaseSpan span;
    span.name = r.text("phase name");
    span.t_start_s = r.f64("phase start");
    span.t_end_s = r.f64("phase end");
    sum.phases.push_back(std::move(span));
  }
  sum.max_cross_track_m = r.f64("max cross-track");
  sum.max_altitude_overshoot_m = r.f64("max altitude overshoot");
  sum.saturation_steps = r.i64("saturation steps");
  const double wall = r.f64("wall time");
  const bool had_csv = r.u64("recorder flag") != 0;
  std::uintmax_t csv_bytes = 0, csv_rows = 0, csv_tail = 0;
  if (had_csv) {
    csv_bytes = r.u64("time-series bytes");
    csv_rows = r.u64("time-series rows");
    csv_tail = r.u64("time-series checksum");
  }
  const std::vector<std::uint8_t> ctl = r.bytes("controller state");
  const std::vector<std::uint8_t> aer = r.bytes("aero state");
  r.finish();
  const auto& waypoints = route.waypoints;
  if (a_wp < 1 || (!waypoints.empty() && a_wp >= static_cast<int>(waypoints.size())) ||
      (waypoints.empty() && a_wp != 1)) {
    throw refuse(fmt::format("waypoint {} is not on this run's route", a_wp));
  }
  const std::string_view ph_view = route.owned_phase(ph);
  if (ph_view.empty()) throw refuse(fmt::format("phase '{}' is not one of this run's", ph));
  // The time series: the file must be there and be the one the checkpoint saw.
  const bool want_csv =
      writer() && !opt.out_dir.empty() && opt.write_timeseries && scn.output.timeseries;
  if (want_csv) {
    if (!had_csv) throw refuse("the interrupted run wrote no time series; this one would");
    const std::filesystem::path file = opt.out_dir / "timeseries.csv";
    const std::uintmax_t from = csv_bytes > kTailBytes ? csv_bytes - kTailBytes : 0;
    std::uint64_t tail = 0;
    try {
      tail = record::file_range_fnv1a64(file, from, csv_bytes);
    } catch (const RuntimeError& e) {
      throw refuse(e.what());
    }
    if (tail != csv_tail) {
      throw refuse(fmt::format("'{}' is not the time series the checkpoint was written with (its "
                               "bytes up to the checkpoint's position differ)",
                               file.string()));
    }
  }
  // Plugin and model state last of the checks (they refuse foreign blobs themselves).
  try {
    controller->restore_state(ctl);
    aero->restore_state(aer);
  } catch (const RuntimeError& e) {
    throw refuse(e.what());
  }

  step_index = k;
  time = t;
  state = st;
  acc_world = acc;
  motors.set_omega(m_omega);
  motors.set_command(m_cmd);
  motors.set_integral(m_int);
  azimuth = az;
  omega_cmd = o_cmd;
  cmd_buffer = c_buf;
  copy_loads(l, loads);
  copy_loads(hl, held_loads);
  loads_at_state = l_at_state;
  aero_force_body = f_aero;
  cmd = c;
  cmd.struct_size = sizeof(evtol_command);
  cmd.rotor_count = n;
  cmd.rotor_omega_cmd_rad_s = cmd_buffer.data();
  route.active_wp = a_wp;
  route.route_complete = r_complete;
  route.t_route_complete = t_complete;
  route.phase = ph_view;
  route.in_deceleration = in_dec;
  route.forward_wp = f_wp;
  route.peak_along_speed = peak;
  summary = std::move(sum);
  wall_accum = wall;
  resumed = true;
  resume_csv_bytes = csv_bytes;
  resume_csv_rows = static_cast<std::size_t>(csv_rows);
  log::get("sim")->info("resumed from checkpoint {} at step {} (t = {} s)", where, k, t);
}

std::filesystem::path Simulation::Impl::write_checkpoint() {
  if (!checkpoints) {
    throw RuntimeError("write_checkpoint: no checkpoint folder set (SimulationOptions::checkpoint.dir)");
  }
  if (!started) start();
  std::vector<std::uint8_t> mine;
  save(mine);
  // one state file per rank (the same body, its own piece of the flow), written by rank 0
  std::vector<record::CheckpointFile> files;
  std::vector<std::vector<std::uint8_t>> all;
  if (ranks)
    all = ranks->gather_blobs(mine);
  else
    all.push_back(std::move(mine));
  for (std::size_t r = 0; r < all.size(); ++r)
    files.push_back({fmt::format("rank_{}.bin", r), std::move(all[r])});
  nlohmann::json meta = checkpoint_meta();
  meta["ranks"] = ranks ? ranks->size() : 1;
  std::filesystem::path dir;
  parallel::on_rank0_or_throw(ranks,
                              [&] { dir = checkpoints->write(step_index, time, meta, files); });
  if (ranks) dir = ranks->broadcast(dir.string());
  last_checkpoint_wall = Clock::now();
  return dir;
}

void Simulation::Impl::maybe_checkpoint() {
  const CheckpointOptions& c = opt.checkpoint;
  bool due = c.every_steps > 0 && step_index % c.every_steps == 0;
  if (!due && c.every_wall_s > 0.0 && step_index % clock_every == 0) {
    due = std::chrono::duration<double>(Clock::now() - last_checkpoint_wall).count() >= c.every_wall_s;
    if (ranks) due = ranks->agree(due);  // rank 0's clock decides for all
  }
  if (due) write_checkpoint();
}

Simulation::Simulation(const config::ScenarioConfig& scenario,
                       std::unique_ptr<Controller> controller, SimulationOptions options)
    : impl_(std::make_unique<Impl>(scenario, std::move(controller), std::move(options))) {}

Simulation::Simulation(const config::ScenarioConfig& scenario, ControlCallback control,
                       SimulationOptions options)
    : Simulation(scenario, make_callback_controller(std::move(control)), std::move(options)) {}

Simulation::~Simulation() = default;

bool Simulation::step() { return impl_->step(); }

const record::RunSummary& Simulation::run() {
  Impl& s = *impl_;
  try {
    auto last_progress = Clock::now();
    const auto start = last_progress;
    const double t_start = s.time;
    while (s.step()) {
      if (s.opt.on_progress && s.step_index % s.clock_every == 0) {
        const auto now = Clock::now();
        if (std::chrono::duration<double>(now - last_progress).count() >=
            s.opt.progress_interval_wall_s) {
          last_progress = now;
          s.opt.on_progress(Progress{s.time, s.t_end,
                                     std::chrono::duration<double>(now - start).count(), t_start,
                                     s.step_index});
        }
      }
    }
  } catch (const PhysicsError&) {
    s.summary.stop_reason = "diverged";
    s.finish();
    throw;
  } catch (...) {
    s.summary.stop_reason = "error";
    s.finish();
    throw;
  }
  s.finish();
  return s.summary;
}

void Simulation::finish() { impl_->finish(); }
std::filesystem::path Simulation::write_checkpoint() { return impl_->write_checkpoint(); }
long long Simulation::step_index() const { return impl_->step_index; }
double Simulation::time_s() const { return impl_->time; }
bool Simulation::done() const { return impl_->stopped; }
const body::RigidBodyState& Simulation::state() const { return impl_->state; }
const Eigen::Vector3d& Simulation::acc_world_m_s2() const { return impl_->acc_world; }
std::span<const double> Simulation::rotor_omega_rad_s() const { return impl_->motors.omega(); }
std::span<const double> Simulation::rotor_omega_cmd_rad_s() const { return impl_->omega_cmd; }
std::string_view Simulation::phase() const { return impl_->route.phase; }
const record::RunSummary& Simulation::summary() const { return impl_->summary; }
const config::ScenarioConfig& Simulation::scenario() const { return impl_->scn; }

record::RunSummary run_in_memory(const config::ScenarioConfig& scenario, ControlCallback control,
                                 record::MemoryTimeSeries* series) {
  SimulationOptions opt;
  opt.extra_sink = series;
  if (series) {
    series->reserve(static_cast<std::size_t>(scenario.time.t_end_s /
                                             std::max(scenario.time.record_dt_s, scenario.time.dt_s)) + 2);
  }
  Simulation sim(scenario, std::move(control), std::move(opt));
  return sim.run();
}

}  // namespace evtol::sim
