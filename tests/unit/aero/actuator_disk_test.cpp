// Actuator-disk rotors in the coupled flow model (aero/actuator_disk.hpp, docs/actuator-disk.md),
// on a perturbed box of plain fluid around the shipped Octorotor (its blades from the vehicle
// file): the discrete sources sum to the blade-element loads to rounding (force, torque, hub
// moments; each rotor and the whole vehicle, with the cell centroids as the points of
// application); a uniform flow past a disk with zero loading stays uniform; a short hover holds
// altitude with the pid_lookahead controller in the loop.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>

#include "evtol/aero/actuator_disk.hpp"
#include "evtol/aero/cfd_model.hpp"
#include "evtol/config/scenario.hpp"
#include "evtol/config/vehicle.hpp"
#include "evtol/core/error.hpp"
#include "evtol/flow/solver.hpp"
#include "evtol/mcd/moving_domain.hpp"
#include "evtol/mesh/msh_io.hpp"
#include "evtol/mesh/tet_mesh.hpp"
#include "evtol/plugin/registry.hpp"
#include "evtol/record/timeseries.hpp"
#include "evtol/sim/simulation.hpp"
#include "unit/aero/fluid_box.hpp"
#include "unit/sim/test_files.hpp"

namespace evtol::aero {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

config::VehicleConfig octorotor() {
  return config::load_vehicle(fs::path(EVTOL_SOURCE_DIR) / "vehicles" / "octorotor" /
                              "vehicle.yaml");
}

TEST(ActuatorDisk, DiscreteSourcesSumToTheBladeElementLoads) {
  const config::VehicleConfig v = octorotor();
  const mesh::TetMesh g = test::fluid_box(0.15);
  ActuatorDiskOptions o;
  ActuatorDisks disks(g, v, o);
  ASSERT_EQ(disks.rotor_count(), 8u);
  EXPECT_GT(disks.source_cells(), 1000u);
  // A non-uniform flow (world frame): swirl about z, shear, a density gradient, and a body
  // that climbs, moves sideways, pitches and yaws in a tilted attitude.
  std::vector<double> q(flow::StateLayout::size(g.n_cells()));
  for (std::int32_t c = 0; c < g.n_cells(); ++c) {
    const double* x = &g.cell_centroid[3 * static_cast<std::size_t>(c)];
    const double rho = 1.2 + 0.02 * x[2];
    const double u = -3.0 * x[1] + 0.5 * x[2], vv = 3.0 * x[0] + 1.0, w = -4.0 + 0.3 * x[0];
    double* qc = &q[flow::StateLayout::at(c, 0)];
    qc[0] = rho;
    qc[1] = rho * u;
    qc[2] = rho * vv;
    qc[3] = rho * w;
    qc[4] = 101325.0 / 0.4 + 0.5 * rho * (u * u + vv * vv + w * w);
  }
  DiskPose pose;
  pose.world_from_body_sample =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pose.world_from_body_source =
      Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      pose.world_from_body_sample;
  pose.cg_velocity_world_m_s = {6.0, -1.0, 1.5};
  pose.omega_body_rad_s = {0.02, 0.3, -0.2};
  std::vector<double> omega;
  for (std::size_t i = 0; i < 8; ++i) omega.push_back(170.0 + 9.0 * static_cast<double>(i));
  disks.update(q.data(), pose, omega);

  Eigen::Vector3d f_total = Eigen::Vector3d::Zero(), m_total = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < 8; ++i) {
    const RotorLoads& l = disks.loads(i);
    const Eigen::Matrix3d ax = disks.disk_axes(i);
    const double sigma = v.rotors[i].spin_direction;
    EXPECT_GT(l.thrust_N, 100.0) << "rotor " << i + 1;
    EXPECT_GT(l.torque_N_m, 5.0) << "rotor " << i + 1;
    const Eigen::Vector3d on_rotor =
        l.thrust_N * ax.col(2) + l.force_e1_N * ax.col(0) + l.force_e2_N * ax.col(1);
    const Eigen::Vector3d hub_moment = l.moment_e1_N_m * ax.col(0) + l.moment_e2_N_m * ax.col(1) -
                                       sigma * l.torque_N_m * ax.col(2);
    Eigen::Vector3d f, m;
    disks.rotor_source_sums(i, f, m);
    // The air gets exactly the reaction: force and moment about the hub, cells as the points.
    const double fs = on_rotor.norm(), ms = hub_moment.norm() + 0.65 * fs;
    EXPECT_LT((f + on_rotor).norm(), 1e-12 * fs) << "rotor " << i + 1;
    EXPECT_LT((m + hub_moment).norm(), 1e-12 * ms) << "rotor " << i + 1;
    EXPECT_NEAR(-f.dot(ax.col(2)), l.thrust_N, 1e-12 * fs);
    EXPECT_NEAR(sigma * m.dot(ax.col(2)), l.torque_N_m, 1e-12 * ms);
    f_total += on_rotor;
    m_total += (disks.hub_body_m(i) - v.cg_m).cross(on_rotor) + hub_moment;
  }
  // The engine's loads (thrust at the hub, −σQa, the rest on the body) give the same total.
  AeroLoads out;
  out.resize(8);
  disks.add_loads(out);
  Eigen::Vector3d f_eng = out.force_body_N, m_eng = out.moment_body_N_m;
  for (std::size_t i = 0; i < 8; ++i) {
    const Eigen::Vector3d a = v.rotors[i].axis.normalized();
    f_eng += out.rotor_thrust_N[i] * a;
    m_eng += (v.rotors[i].position_m - v.cg_m).cross(out.rotor_thrust_N[i] * a) -
             v.rotors[i].spin_direction * out.rotor_torque_N_m[i] * a;
  }
  EXPECT_LT((f_eng - f_total).norm(), 1e-12 * f_total.norm());
  EXPECT_LT((m_eng - m_total).norm(), 1e-12 * (m_total.norm() + f_total.norm()));
  // The cells' world-frame sources, summed as the flow receives them.
  const Eigen::Matrix3d rt = pose.world_from_body_source.transpose();
  Eigen::Vector3d f_air = Eigen::Vector3d::Zero(), m_air = Eigen::Vector3d::Zero();
  const auto cf = disks.cell_force_world();
  const auto cells = disks.cells();
  for (std::size_t s = 0; s < cells.size(); ++s) {
    const Eigen::Vector3d fb = rt * Eigen::Vector3d(cf[3 * s], cf[3 * s + 1], cf[3 * s + 2]);
    const Eigen::Map<const Eigen::Vector3d> x(
        &g.cell_centroid[3 * static_cast<std::size_t>(cells[s])]);
    f_air += fb;
    m_air += (x - v.cg_m).cross(fb);
  }
  EXPECT_LT((f_air + f_total).norm(), 1e-12 * f_total.norm());
  EXPECT_LT((m_air + m_total).norm(), 1e-12 * (m_total.norm() + f_total.norm()));

  // Energy: with the sources turned as the flow is sampled, Σ (f·u + profile heat) over the
  // cells is the shaft power Σ Q ω plus the work of the moving disks, Σ (−F)·v_point (the same
  // weights sample u and spread f; lift does no work on the section's relative wind).
  pose.world_from_body_source = pose.world_from_body_sample;
  disks.update(q.data(), pose, omega);
  std::vector<double> w(q.size()), r(q.size(), 0.0);
  for (std::int32_t c = 0; c < g.n_cells(); ++c) {
    const double* qc = &q[flow::StateLayout::at(c, 0)];
    double* wc = &w[flow::StateLayout::at(c, 0)];
    wc[0] = qc[0];
    for (int k = 1; k < 4; ++k) wc[k] = qc[k] / qc[0];
  }
  disks.subtract_from_residual(w.data(), r.data());
  double energy = 0.0, expected = 0.0, scale = 0.0;
  for (std::int32_t c = 0; c < g.n_cells(); ++c) energy -= r[flow::StateLayout::at(c, 4)];
  const Eigen::Vector3d v_cg = pose.world_from_body_sample.transpose() * pose.cg_velocity_world_m_s;
  for (std::size_t i = 0; i < 8; ++i) {
    Eigen::Vector3d f, m;
    disks.rotor_source_sums(i, f, m);
    const Eigen::Vector3d hub = disks.hub_body_m(i);
    const Eigen::Vector3d v_hub = v_cg + pose.omega_body_rad_s.cross(hub - v.cg_m);
    expected += disks.loads(i).torque_N_m * omega[i] + f.dot(v_hub) + pose.omega_body_rad_s.dot(m);
    scale += disks.loads(i).power_W + f.norm() * v_hub.norm();
  }
  EXPECT_GT(scale, 1e4);
  EXPECT_NEAR(energy, expected, 1e-11 * scale);
}

/// Constant translation of the whole grid (world frame).
TEST(ActuatorDisk, UniformFlowPastADiskWithZeroLoadingStaysUniform) {
  const config::VehicleConfig v = octorotor();
  const mesh::TetMesh g = test::fluid_box(0.15);
  const Eigen::Vector3d vel(9.0, -2.0, 1.5);  // body and air move together: no relative wind
  flow::BoundaryCondition far;
  far.type = flow::BcType::farfield;
  far.rho = 1.225;
  far.p = 101325.0;
  for (int k = 0; k < 3; ++k) far.vel[k] = vel[k];
  flow::BoundaryCondition wall;  // slip wall (default)
  flow::EulerSolver solver(g, flow::SchemeOptions{}, {far, wall});
  auto motion = std::make_shared<mcd::ConstantMotion>(vel, Eigen::Vector3d::Zero());
  mcd::MovingDomain domain(g, motion, v.cg_m);
  solver.set_motion(&domain);
  solver.set_primitive([&](const double*, double* w) {
    w[0] = 1.225;
    w[1] = vel.x();
    w[2] = vel.y();
    w[3] = vel.z();
    w[4] = 101325.0;
  });
  const std::vector<double> q0 = solver.q();
  ActuatorDisks disks(g, v, ActuatorDiskOptions{});
  solver.set_source(&disks);
  DiskPose pose;
  pose.cg_velocity_world_m_s = vel;
  const std::vector<double> omega(8, 0.0);  // rotors stopped: no loading in still relative air
  flow::TimeOptions to;
  to.integrator = flow::Integrator::ssp_rk3;
  to.dt = 1e-4;
  for (int n = 0; n < 10; ++n) {
    disks.update(solver.q().data(), pose, omega);
    for (std::size_t i = 0; i < 8; ++i) {
      ASSERT_LT(std::fabs(disks.loads(i).thrust_N), 1e-9);
      ASSERT_LT(std::fabs(disks.loads(i).torque_N_m), 1e-9);
    }
    solver.step(to);
  }
  double dev = 0.0;
  for (std::size_t k = 0; k < q0.size(); ++k)
    dev = std::max(dev, std::fabs(solver.q()[k] - q0[k]) / (std::fabs(q0[k]) + 1.0));
  EXPECT_LT(dev, 1e-11);
}

TEST(ActuatorDisk, GridsAndParamsItCannotTakeAreRefusedByName) {
  const config::VehicleConfig v = octorotor();
  const mesh::TetMesh g = test::fluid_box(0.0);
  ActuatorDiskOptions o;
  o.kernel_width_m = 0.05;  // narrower than the 0.35 m cells
  try {
    ActuatorDisks d(g, v, o);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rotor 'rotor_1'"));
    EXPECT_THAT(e.what(), HasSubstr("too coarse"));
  }
  config::VehicleConfig bare = v;
  bare.rotors[2].blade.present = false;
  try {
    ActuatorDisks d(g, bare, ActuatorDiskOptions{});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("blade of rotor 'rotor_3'"));
  }
  config::AeroModelConfig a;
  a.type = "cfd";
  a.where = {"scn.yaml", 4, 2};
  a.params_yaml = "{grid: x.msh, actuator: {radial_stations: 8}}";
  try {
    make_aero_model(a, v);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("only with rotors: actuator"));
  }
  a.params_yaml = "{grid: x.msh, rotors: actuator, actuator: {kernel_widht_cells: 3}}";
  try {
    make_aero_model(a, v);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("kernel_widht_cells"));
  }
  a.params_yaml = "{grid: x.msh, rotors: actuator, flow_step: implicit}";
  try {
    make_aero_model(a, v);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("flow_step"));
    EXPECT_THAT(e.what(), HasSubstr("cn_lusgs"));
  }
  a.params_yaml = "{grid: x.msh, rotors: actuator, flow_step: cn_lusgs, pseudo_cfl: -1}";
  try {
    make_aero_model(a, v);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("pseudo_cfl"));
  }
  // the flow's scheme: the flow case's reader (flow::read_scheme_options), its keys and values
  for (const char* bad : {"{grid: x.msh, rotors: actuator, scheme: {ordr: 1}}",
                          "{grid: x.msh, rotors: actuator, scheme: {order: 3}}",
                          "{grid: x.msh, rotors: actuator, scheme: {limiter: minmod}}"}) {
    a.params_yaml = bad;
    try {
      make_aero_model(a, v);
      FAIL() << bad;
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), testing::AnyOf(HasSubstr("ordr"), HasSubstr("order"),
                                           HasSubstr("limiter")))
          << bad;
    }
  }
  // the inner solver's switch freezing and Newton-Krylov: cn_lusgs only
  for (const char* bad : {"{grid: x.msh, rotors: actuator, freeze_switches_at: 2}",
                          "{grid: x.msh, rotors: actuator, flow_step: cn_lusgs, freeze_limiter: "
                          "true}",
                          "{grid: x.msh, rotors: actuator, flow_step: cn_rrk, inner_krylov: 5}",
                          "{grid: x.msh, rotors: actuator, flow_step: cn_lusgs, "
                          "krylov_preconditioner: roe}",
                          "{grid: x.msh, rotors: actuator, flow_step: cn_lusgs, inner_krylov: 5, "
                          "krylov_preconditioner: ilu}"}) {
    a.params_yaml = bad;
    try {
      make_aero_model(a, v);
      FAIL() << bad;
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), testing::AnyOf(HasSubstr("freeze_switches_at"),
                                           HasSubstr("freeze_limiter"), HasSubstr("inner_krylov"),
                                           HasSubstr("krylov_preconditioner")))
          << bad;
    }
  }
}

/// The shipped Octorotor hover (pid_lookahead) on actuator disks in a box of plain fluid.
TEST(ActuatorDisk, ShortHoverHoldsAltitudeWithTheControllerInTheLoop) {
  const fs::path dir = test::fresh_path("actuator_hover");
  fs::create_directories(dir);
  mesh::write_msh22(dir / "grid.msh", test::fluid_box(0.15, 0.5));
  config::ScenarioConfig sc = config::load_scenario(fs::path(EVTOL_SOURCE_DIR) / "scenarios" /
                                                    "maneuvers" / "octorotor_hover.yaml");
  sc.output.timeseries_digits = 17;
  sc.time.t_end_s = 0.04;
  sc.time.dt_s = 1e-3;
  sc.aero.type = "cfd";
  sc.aero.params_yaml = "{grid: " + (dir / "grid.msh").string() + ", rotors: actuator}";
  plugin::Registry reg;
  plugin::SearchPathOptions spo;
  spo.cli = {EVTOL_PLUGIN_DIR};
  spo.use_env = false;
  reg.scan(plugin::search_path(spo));
  record::MemoryTimeSeries series;
  sim::SimulationOptions so;
  so.out_dir = dir;
  so.extra_sink = &series;
  const CfdModel* model = nullptr;  // the run's model, to read its disks at the end
  so.aero_factory = [&model](const config::AeroModelConfig& a, const AeroContext& c) {
    auto m = make_aero_model(a, c);
    model = dynamic_cast<const CfdModel*>(m.get());
    return m;
  };
  sim::Simulation sim(
      sc, sim::make_instance_controller(reg.create_controller(sc.controller, sc.vehicle)), so);
  const record::RunSummary sum = sim.run();
  EXPECT_EQ(sum.aero_model, "cfd");
  EXPECT_EQ(sum.steps, 40);
  // 40 ms is the disks' impulsive start: at t = 0 there is no inflow, the disks give about
  // 1.45 × the weight (BEMT's hover thrust at the same speed is the weight: 8 × 494.8 N,
  // docs/bemt.md) and the downwash builds over ≈ 0.2 s (docs/actuator-disk.md). The controller
  // sees the climb and commands less thrust; the vehicle stays within 6 mm of 10 m.
  const double weight = sc.vehicle.mass_kg * 9.80665;
  const auto& tt = series.column("thrust_total");
  const auto& cmd = series.column("thrust_cmd_total");
  const auto& z = series.column("z");
  const auto& t = series.column("t");
  const std::size_t last = z.size() - 1;
  for (std::size_t k = 1; k <= last; ++k) {
    EXPECT_GT(tt[k], 1.2 * weight) << "t = " << t[k];
    EXPECT_LT(tt[k], 1.7 * weight) << "t = " << t[k];
    EXPECT_NEAR(z[k], 10.0, 6e-3) << "t = " << t[k];
  }
  EXPECT_LT(cmd[last], cmd[1] - 0.01 * weight);
  // The downwash through every disk builds up.
  ASSERT_NE(model, nullptr);
  ASSERT_NE(model->disks(), nullptr);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_GT(model->disks()->loads(i).induced_velocity_m_s, 1.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace evtol::aero
