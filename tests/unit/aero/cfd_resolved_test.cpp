// The cfd model with resolved rotors (`rotors: resolved`, docs/coupling.md): a rotor zone with two
// blades (tests/unit/aero/bladed_rotor_grid.hpp, 8 k cells) spun up through the stepping
// contract (8 steps of 2°). Each step the zone is where the engine's azimuth puts it, the blades' shaft power
// τ ω equals their pressure work computed from the solver's own face grid speeds, and the loads
// are the blades' (thrust along the axis, torque about it, the rest about the CG); a grid
// without the rotor's zone is refused by name.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <vector>

#include "evtol/aero/cfd_model.hpp"
#include "evtol/config/scenario.hpp"
#include "evtol/core/error.hpp"
#include "evtol/flow/solver.hpp"
#include "evtol/loads/surface_loads.hpp"
#include "evtol/mcd/motion.hpp"
#include "evtol/mcd/sliding_exchange.hpp"
#include "unit/aero/bladed_rotor_grid.hpp"
#include "unit/loads/cavity_grid.hpp"
#include "unit/sim/test_files.hpp"
#include "unit/mcd/vtu_points.hpp"

namespace evtol::aero {
namespace {

using ::testing::HasSubstr;

/// One physical step of the stepping contract with the rotor at a constant speed (rad/s): advance
/// from azimuth `psi` (rad), commit, and `psi` becomes the step's end azimuth in [0, 2π).
void spin_one_step(CfdModel& model, const body::RigidBodyState& body, double t0_s, double dt_s,
                   double omega_rad_s, double& psi, AeroLoads& out) {
  const std::vector<double> w{omega_rad_s}, a0{psi};
  psi = std::fmod(psi + omega_rad_s * dt_s, 2.0 * std::numbers::pi);
  const std::vector<double> a1{psi};
  StepMotion m;
  m.t0_s = t0_s;
  m.dt_s = dt_s;
  m.start = &body;
  m.predicted_end = &body;
  m.rotor_omega_start_rad_s = w;
  m.rotor_omega_half_rad_s = w;
  m.rotor_omega_end_rad_s = w;
  m.rotor_azimuth_start_rad = a0;
  m.rotor_azimuth_end_rad = a1;
  model.advance(m, out);
  StepEnd e;
  e.time_s = t0_s + dt_s;
  e.state = &body;
  e.rotor_omega_rad_s = w;
  e.rotor_azimuth_rad = a1;
  model.commit(e);
}

TEST(CfdResolvedRotors, ShaftPowerIsTheBladesPressureWorkAndTheZoneTurnsByTheAzimuth) {
  auto grid = std::make_shared<const mesh::TetMesh>(test::make_bladed_rotor_grid());
  const mesh::TetMesh& g = *grid;
  const config::VehicleConfig v = test::one_rotor_vehicle(150.0);
  CfdParams p;
  p.rotors = CfdRotors::resolved;
  CfdModel model(grid, v, p);
  // 2° of the rotor at hover speed per step (time.rotor_deg_per_step: 2).
  const double dt = 2.0 * std::numbers::pi / 180.0 / 150.0;
  ASSERT_LT(dt, model.step_bound().dt_max_s);

  body::RigidBodyState body;  // held at the origin, level
  // A motor lag from 60 to 150 rad/s: ω(t) = 150 − 90 e^{−t/τ}, τ = 20 ms.
  auto omega = [](double t) { return 150.0 - 90.0 * std::exp(-t / 0.02); };
  double psi = 0.3;  // the engine's azimuth (Simpson on the three speeds), in [0, 2π)
  int rotor_cell = -1;
  for (int c = 0; c < g.n_cells() && rotor_cell < 0; ++c)
    if (g.zone_names[static_cast<std::size_t>(g.cell_zone[static_cast<std::size_t>(c)])] ==
        "domain_rotor_1")
      rotor_cell = c;
  ASSERT_GE(rotor_cell, 0);
  const auto& parts = model.surface_loads();
  const loads::WallParts wall = loads::map_wall_parts(g, v);
  AeroLoads out;
  out.resize(1);
  const int steps = 8;
  for (int k = 0; k < steps; ++k) {
    const double t0 = k * dt;
    std::vector<double> w0{omega(t0)}, wh{omega(t0 + dt / 2)}, we{omega(t0 + dt)};
    std::vector<double> a0{psi};
    psi += dt / 6.0 * (w0[0] + 4.0 * wh[0] + we[0]);
    if (psi >= 2.0 * std::numbers::pi) psi -= 2.0 * std::numbers::pi;
    std::vector<double> a1{psi};
    StepMotion m;
    m.t0_s = t0;
    m.dt_s = dt;
    m.start = &body;
    m.predicted_end = &body;
    m.rotor_omega_start_rad_s = w0;
    m.rotor_omega_half_rad_s = wh;
    m.rotor_omega_end_rad_s = we;
    m.rotor_azimuth_start_rad = a0;
    m.rotor_azimuth_end_rad = a1;
    model.advance(m, out);

    // The rotor zone at the step's end is the reference turned by ψ(t0 + dt) about the hub.
    const flow::FlowGeometry& geo = model.flow_solver().geometry();
    const Eigen::Matrix3d r = mcd::rotation_from_vector(psi * Eigen::Vector3d::UnitZ());
    const auto c3 = static_cast<std::size_t>(3 * rotor_cell);
    const Eigen::Vector3d placed(geo.cell_centroid()[c3], geo.cell_centroid()[c3 + 1],
                                 geo.cell_centroid()[c3 + 2]);
    const Eigen::Vector3d ref(g.cell_centroid[c3], g.cell_centroid[c3 + 1],
                              g.cell_centroid[c3 + 2]);
    EXPECT_NEAR((placed - r * ref).norm(), 0.0, 1e-12) << "step " << k;

    // Shaft power τ ω against the blades' pressure work on the air from the solver's own face
    // speeds: W = −Σ (p_f − p_ref) V_g,f |S_f| (S_f out of the fluid, into the blade).
    const std::vector<double>& q = model.flow_solver().q();
    const double gm1 = model.flow_solver().scheme().gamma - 1.0;
    double work = 0.0, scale = 0.0;
    for (auto i = wall.part_begin[1]; i < wall.part_begin[2]; ++i) {
      const auto b = static_cast<std::size_t>(wall.faces[static_cast<std::size_t>(i)]);
      const std::size_t f = static_cast<std::size_t>(g.n_interior_faces) + b;
      const double* qc = &q[flow::StateLayout::at(g.face_owner[f], 0)];
      const double pf =
          gm1 * (qc[4] - 0.5 * (qc[1] * qc[1] + qc[2] * qc[2] + qc[3] * qc[3]) / qc[0]);
      const Eigen::Vector3d s(geo.face_area()[3 * f], geo.face_area()[3 * f + 1],
                              geo.face_area()[3 * f + 2]);
      const double vg = geo.face_grid_speed()[f];
      work -= (pf - p.air_pressure_Pa) * vg * s.norm();
      scale += std::abs((pf - p.air_pressure_Pa) * vg) * s.norm();
    }
    const loads::RotorLoads& rl = parts.rotors[0];
    EXPECT_NEAR(rl.shaft_power_W, work, 1e-10 * scale) << "step " << k;
    EXPECT_NEAR(rl.pressure_work_W, work, 1e-10 * scale) << "step " << k;
    EXPECT_DOUBLE_EQ(rl.shaft_power_W, we[0] * rl.torque_N_m);
    // The engine gets the blades' thrust and torque.
    EXPECT_EQ(out.rotor_thrust_N[0], rl.thrust_N);
    EXPECT_EQ(out.rotor_torque_N_m[0], rl.torque_N_m);
    StepEnd e;
    e.time_s = t0 + dt;
    e.state = &body;
    e.rotor_omega_rad_s = we;
    e.rotor_azimuth_rad = a1;
    model.commit(e);
  }
  // The air resists the turning blades: a torque against the spin, work done on the air.
  EXPECT_GT(parts.rotors[0].torque_N_m, 0.0);
  EXPECT_GT(parts.rotors[0].pressure_work_W, 0.0);
}

// The flow snapshot (out_dir/cfd/flow/*.vtu) shows the rotor zone where the solver has it: the
// reference turned by the engine's azimuth at the snapshot's time about the hub; the body zone
// stays at the reference (the body frame).
TEST(CfdResolvedRotors, TheSnapshotShowsTheRotorZoneTurnedToItsAzimuth) {
  auto grid = std::make_shared<const mesh::TetMesh>(test::make_bladed_rotor_grid());
  const mesh::TetMesh& g = *grid;
  const config::VehicleConfig v = test::one_rotor_vehicle(150.0);
  CfdParams p;
  p.rotors = CfdRotors::resolved;
  p.out_dir = test::fresh_path("cfd_snapshot");
  p.snapshot_every_steps = 1;
  CfdModel model(grid, v, p);
  const double dt = 2.0 * std::numbers::pi / 180.0 / 150.0;  // 2 degrees a step
  body::RigidBodyState body;
  AeroLoads out;
  out.resize(1);
  double psi = 5.9;  // wraps past 2 pi on the way
  for (int k = 0; k < 3; ++k) spin_one_step(model, body, k * dt, dt, 150.0, psi, out);
  const std::vector<double> x =
      testing_sliding::vtu_points(p.out_dir / "cfd" / "flow" / "flow_00000003.vtu");
  ASSERT_EQ(x.size(), g.node_xyz.size());
  const int rz = g.zone_index("domain_rotor_1");
  std::vector<int> zone(static_cast<std::size_t>(g.n_nodes()), -1);
  for (int c = 0; c < g.n_cells(); ++c)
    for (int k = 0; k < 4; ++k)
      zone[static_cast<std::size_t>(g.cell_nodes[4 * static_cast<std::size_t>(c) + k])] =
          g.cell_zone[static_cast<std::size_t>(c)];
  const Eigen::Matrix3d r = mcd::rotation_from_vector(psi * Eigen::Vector3d::UnitZ());
  double rotor_err = 0, body_err = 0;
  int rotor_nodes = 0;
  for (std::size_t n = 0; n < zone.size(); ++n) {
    const Eigen::Vector3d x0(g.node_xyz[3 * n], g.node_xyz[3 * n + 1], g.node_xyz[3 * n + 2]);
    const Eigen::Vector3d y(x[3 * n], x[3 * n + 1], x[3 * n + 2]);
    if (zone[n] == rz) {
      rotor_err = std::max(rotor_err, (y - r * x0).norm());
      ++rotor_nodes;
    } else {
      body_err = std::max(body_err, (y - x0).norm());
    }
  }
  EXPECT_GT(rotor_nodes, 100);
  EXPECT_LT(rotor_err, 1e-12);
  EXPECT_EQ(body_err, 0.0);
  std::filesystem::remove_all(p.out_dir);
}

/// The bladed rotor spun at a constant 150 rad/s from still air for `steps` physical steps of
/// `deg` degrees; the model's flow state, blade loads and cost after them.
struct SpunRotor {
  std::vector<double> q;
  double thrust_N = 0.0, torque_N_m = 0.0;
  CfdStepCost cost;
  long recomputes = 0;
};
SpunRotor spin_bladed_rotor(const CfdParams& base, int steps, double deg) {
  auto grid = std::make_shared<const mesh::TetMesh>(test::make_bladed_rotor_grid());
  const config::VehicleConfig v = test::one_rotor_vehicle(150.0);
  CfdParams p = base;
  p.rotors = CfdRotors::resolved;
  CfdModel model(grid, v, p);
  const double w = 150.0, dt = deg * std::numbers::pi / 180.0 / w;
  body::RigidBodyState body;
  AeroLoads out;
  out.resize(1);
  double psi = 0.0;
  for (int k = 0; k < steps; ++k) spin_one_step(model, body, k * dt, dt, w, psi, out);
  SpunRotor r;
  r.q = model.flow_solver().q();
  r.thrust_N = out.rotor_thrust_N[0];
  r.torque_N_m = out.rotor_torque_N_m[0];
  r.cost = model.cost();
  r.recomputes = model.sliding_exchange()->recomputes();
  return r;
}

// Crank–Nicolson across the sliding interface (docs/coupling.md "Flow step"): one CN step per
// physical step places the grid once, at the slab's middle, so the overlap is computed once per
// physical step (SSP-RK3: once per sub-step, and once for the stable step's evaluation at the
// step's start). Both inner solvers, iterated far below the default criterion, give the blade
// torque and the state within 2 and 5 % (measured: 1.1 %) — LU-SGS too, although its sweeps stop at the
// interface (exchange faces enter its diagonal only) and only the residual couples the two
// sides; at the default criterion LU-SGS needs half RRK's residual evaluations.
TEST(CfdResolvedRotors, CrankNicolsonCrossesTheSlidingInterfaceWithOneOverlapAStep) {
  const int steps = 3;
  const double deg = 5.0;
  CfdParams tight;
  tight.inner_max = 200;
  tight.inner_drop = 1e-6;
  tight.flow_step = CfdFlowStep::cn_lusgs;
  const SpunRotor lusgs = spin_bladed_rotor(tight, steps, deg);
  tight.flow_step = CfdFlowStep::cn_rrk;
  const SpunRotor rrk = spin_bladed_rotor(tight, steps, deg);
  EXPECT_EQ(lusgs.recomputes, steps);
  EXPECT_EQ(rrk.recomputes, steps);
  // Far below the default criterion (both stop above 1e-6 in some steps at 200 iterations;
  // docs/coupling.md "Flow step"): the blade torque within 2 %, and the RMS difference of the
  // energy within 5 % of its RMS change from still air (measured: 1.1 % each).
  const CfdParams air;
  const double e0 = air.air_pressure_Pa / 0.4;  // still air's energy per volume, J/m³
  double diff2 = 0.0, change2 = 0.0, diff_max = 0.0;
  for (std::size_t i = 4; i < lusgs.q.size(); i += 5) {  // energy per volume
    const double d = lusgs.q[i] - rrk.q[i];
    diff2 += d * d;
    diff_max = std::max(diff_max, std::abs(d));
    change2 += (rrk.q[i] - e0) * (rrk.q[i] - e0);
  }
  EXPECT_GT(change2, 0.0);
  EXPECT_LT(std::sqrt(diff2), 0.05 * std::sqrt(change2));
  EXPECT_NEAR(lusgs.torque_N_m, rrk.torque_N_m, 0.02 * std::abs(rrk.torque_N_m));
  std::printf("CN across the interface, %d steps of %g deg, drop 1e-6 (at most 200): LU-SGS %ld "
              "inner iterations (%ld steps at the cap, worst drop %.3g), RRK %ld (%ld, %.3g); "
              "RMS dE %.3g of an RMS change %.3g J/m3 (max %.3g); torque %.7g / %.7g N m\n",
              steps, deg, lusgs.cost.inner_sweeps, lusgs.cost.inner_unconverged,
              lusgs.cost.worst_inner_drop, rrk.cost.inner_sweeps, rrk.cost.inner_unconverged,
              rrk.cost.worst_inner_drop, std::sqrt(diff2 / (lusgs.q.size() / 5)),
              std::sqrt(change2 / (lusgs.q.size() / 5)), diff_max, lusgs.torque_N_m,
              rrk.torque_N_m);
  // The default criterion (drop 1e-3, at most 30): LU-SGS's residual evaluations are fewer.
  CfdParams def;
  def.flow_step = CfdFlowStep::cn_lusgs;
  const SpunRotor l3 = spin_bladed_rotor(def, steps, deg);
  def.flow_step = CfdFlowStep::cn_rrk;
  const SpunRotor r3 = spin_bladed_rotor(def, steps, deg);
  EXPECT_LT(l3.cost.residual_evaluations, r3.cost.residual_evaluations);
  const SpunRotor ex = spin_bladed_rotor(CfdParams{}, 1, deg);
  EXPECT_GT(ex.cost.substeps, 3);
  EXPECT_EQ(ex.recomputes, ex.cost.substeps + 1);
  std::printf("drop 1e-3, at most 30: LU-SGS %ld, RRK %ld inner iterations in %d steps (%ld and "
              "%ld residual evaluations; %ld and %ld steps at the cap, worst drops %.3g, %.3g); "
              "SSP-RK3 %ld sub-steps (%ld residual evaluations) a step\n",
              l3.cost.inner_sweeps, r3.cost.inner_sweeps, steps,
              l3.cost.residual_evaluations, r3.cost.residual_evaluations,
              l3.cost.inner_unconverged, r3.cost.inner_unconverged, l3.cost.worst_inner_drop,
              r3.cost.worst_inner_drop, ex.cost.substeps, ex.cost.residual_evaluations);
}

TEST(CfdResolvedRotors, AGridWithoutTheRotorsZoneIsRefusedByName) {
  const test::CavityGrid c = test::make_cavity_grid("wall_rotor_1", 0.0);
  auto grid = std::make_shared<const mesh::TetMesh>(c.grid);
  config::VehicleConfig v = test::one_rotor_vehicle();
  CfdParams p;
  p.rotors = CfdRotors::resolved;
  try {
    CfdModel model(grid, v, p);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rotors: resolved needs every rotor"));
    EXPECT_THAT(e.what(), HasSubstr("missing for: rotor_1"));
  }
}

}  // namespace
}  // namespace evtol::aero

namespace evtol::aero {
namespace {

/// The Octorotor scenario `dir`/s.yaml with `keys` (YAML lines) added, loaded.
config::ScenarioConfig load_octorotor_scenario(const std::filesystem::path& dir,
                                               const std::string& keys) {
  const std::filesystem::path vehicle =
      std::filesystem::path(EVTOL_SOURCE_DIR) / "vehicles" / "octorotor" / "vehicle.yaml";
  std::ofstream(dir / "s.yaml") << "name: t\nvehicle: " << vehicle.string()
                                << "\ncontroller: {type: pid_lookahead}\n" << keys
                                << "\nstop: {on_route_complete: false}\n";
  return config::load_scenario(dir / "s.yaml");
}

// time.rotor_deg_per_step sets the physical step from the fastest rotor's hover speed; with
// dt_s as well it is refused.
TEST(CfdResolvedRotors, TheStepInDegreesOfTheFastestRotor) {
  namespace fs = std::filesystem;
  const fs::path dir = test::fresh_path("rotor_deg");
  fs::create_directories(dir);
  const config::ScenarioConfig s =
      load_octorotor_scenario(dir, "time: {rotor_deg_per_step: 1.5}");
  double w_max = 0.0;
  for (const auto& r : s.vehicle.rotors) w_max = std::max(w_max, r.omega_hover_rad_s);
  EXPECT_DOUBLE_EQ(s.time.dt_s, 1.5 * std::numbers::pi / 180.0 / w_max);
  EXPECT_NEAR(s.time.dt_s, 1.2953e-4, 1e-8);  // 202.109 rad/s (1930 rpm)
  try {
    load_octorotor_scenario(dir, "time: {rotor_deg_per_step: 1.5, dt_s: 0.001}");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("time.rotor_deg_per_step"));
    EXPECT_THAT(e.what(), HasSubstr("either dt_s or rotor_deg_per_step"));
  }
  fs::remove_all(dir);
}

// A resolved-rotor scenario that gives neither dt_s nor rotor_deg_per_step steps at the
// sweep's 1.5° of the fastest rotor; the other models keep dt_s's default.
TEST(CfdResolvedRotors, WithoutAStepTheResolvedBladesTakeTheSweepsDegrees) {
  namespace fs = std::filesystem;
  const fs::path dir = test::fresh_path("rotor_deg_default");
  fs::create_directories(dir);
  auto load = [&](const std::string& aero, const std::string& time) {
    return load_octorotor_scenario(dir, "aero: " + aero + time);
  };
  const std::string resolved = "{type: cfd, params: {grid_level: coarse, rotors: resolved}}";
  const config::ScenarioConfig with_step = load(resolved, "\ntime: {rotor_deg_per_step: 1.5}");
  EXPECT_NEAR(with_step.time.dt_s, 1.2953e-4, 1e-8);
  EXPECT_EQ(load(resolved, "").time.dt_s, with_step.time.dt_s);
  EXPECT_EQ(load(resolved, "\ntime: {t_end_s: 0.5}").time.dt_s, with_step.time.dt_s);
  EXPECT_EQ(load(resolved, "\ntime: {dt_s: 2.0e-4}").time.dt_s, 2.0e-4);
  EXPECT_EQ(load("{type: cfd, params: {grid_level: coarse, rotors: actuator}}", "").time.dt_s,
            1e-3);
  EXPECT_EQ(load("{type: rpm}", "").time.dt_s, 1e-3);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace evtol::aero
