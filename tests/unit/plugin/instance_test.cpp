// Instances across the seam: exceptions inside a plugin come back as engine errors with the
// plugin's message; checkpoints; metric evaluation; logging through the host callback; and the
// example hover_hold controller actually holding a vehicle in a closed loop.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>

#include <Eigen/Geometry>

#include <cmath>
#include <map>

#include "evtol/core/log.hpp"
#include "plugin_test_util.hpp"

namespace evtol::plugin {
namespace {
using ::testing::HasSubstr;
using namespace evtol::plugin::testing;

struct Buffers {
  evtol_state state{};
  evtol_route_view route{};
  evtol_command cmd{};
  std::vector<double> omega = std::vector<double>(4, 0.0), omega_cmd = std::vector<double>(4, 0.0);
  Buffers() {
    state.struct_size = sizeof state;
    state.quat_world_from_body[0] = 1.0;
    state.rotor_count = omega.size();
    state.rotor_omega_rad_s = omega.data();
    route.struct_size = sizeof route;
    route.switch_threshold_m = 0.3;
    cmd.struct_size = sizeof cmd;
    cmd.rotor_count = omega_cmd.size();
    cmd.rotor_omega_cmd_rad_s = omega_cmd.data();
  }
};

class Instances : public ::testing::Test {
 protected:
  void SetUp() override { reg_.scan(dirs({"good"})); }
  Registry reg_;
  Buffers b_;
};

TEST_F(Instances, ExceptionInUpdateBecomesRuntimeErrorWithThePluginsMessage) {
  auto ctl = reg_.create_controller(request("thrower", "{fail_at_s: 1.0}"), nullptr);
  ctl.reset(b_.state, b_.route);
  b_.state.time_s = 0.5;
  ctl.update(b_.state, b_.route, 0.01, b_.cmd);
  EXPECT_DOUBLE_EQ(b_.omega_cmd[3], 100.0);
  b_.state.time_s = 1.25;
  const std::string msg =
      message_of<RuntimeError>([&] { ctl.update(b_.state, b_.route, 0.01, b_.cmd); });
  EXPECT_THAT(msg, HasSubstr("controller 'thrower' ("));
  EXPECT_THAT(msg, HasSubstr("libevtol_controller_thrower.so): update() at t = 1.250000 s failed: "
                             "rotor 3 command diverged (NaN)"));
}

TEST_F(Instances, SdkConfigErrorInResetBecomesConfigErrorAtTheRequest) {
  auto ctl = reg_.create_controller(request("thrower", "{refuse_reset: true}"), nullptr);
  const std::string msg = message_of<ConfigError>([&] { ctl.reset(b_.state, b_.route); });
  EXPECT_THAT(msg, HasSubstr("inline.yaml:3:9: error: controller.type: controller 'thrower'"));
  EXPECT_THAT(msg, HasSubstr("reset() failed: the route is too short for this controller"));
}

TEST_F(Instances, ThrowingConstructorIsACreateError) {
  const std::string msg = message_of<ConfigError>(
      [&] { (void)reg_.create_controller(request("thrower", "{refuse_create: true}"), nullptr); });
  EXPECT_THAT(msg, HasSubstr("create() refused: refuse_create is set, so no instance for you"));
}

TEST_F(Instances, CheckpointRoundTrip) {
  auto ctl = reg_.create_controller(request("schema_probe", "{gain_kp: 1}"), nullptr);
  ctl.reset(b_.state, b_.route);
  ctl.reset(b_.state, b_.route);
  const auto saved = ctl.save_state();
  ASSERT_EQ(saved.size(), 2u);
  EXPECT_EQ(saved[0], 2);
  auto other = reg_.create_controller(request("schema_probe", "{gain_kp: 1}"), nullptr);
  other.restore_state(saved);
  other.update(b_.state, b_.route, 0.01, b_.cmd);
  EXPECT_EQ(b_.cmd.active_waypoint, 2);
  const std::vector<std::uint8_t> junk{1, 2, 3};
  EXPECT_THAT(message_of<RuntimeError>([&] { other.restore_state(junk); }),
              HasSubstr("restore_state() failed: not a schema_probe checkpoint"));
}

TEST_F(Instances, InstanceKeepsItsLibraryAfterTheRegistryIsGone) {
  std::optional<ControllerInstance> ctl;
  {
    Registry local;
    local.scan(dirs({"good"}));
    ctl.emplace(local.create_controller(request("schema_probe", "{gain_kp: 7}"), nullptr));
  }
  ctl->update(b_.state, b_.route, 0.01, b_.cmd);  // would crash if the .so were unloaded
  EXPECT_DOUBLE_EQ(b_.cmd.thrust_N, 7.0);
}

TEST_F(Instances, PluginLogLinesGoThroughTheHostToSpdlog) {
  auto ring = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(16);
  auto logger = log::get("plugin.schema_probe");
  logger->sinks().push_back(ring);
  (void)reg_.create_controller(request("schema_probe", "{gain_kp: 1.25}"), nullptr);
  logger->sinks().pop_back();
  const auto lines = ring->last_formatted();
  ASSERT_FALSE(lines.empty());
  EXPECT_THAT(lines.back(), HasSubstr("[plugin.schema_probe]"));
  EXPECT_THAT(lines.back(), HasSubstr("created with gain_kp=1.25"));
}

// ------------------------------------------------------------------ metrics
struct Collected {
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> texts;
  std::vector<std::string> curves, rows;
};

evtol_result_sink make_sink(Collected& c) {
  evtol_result_sink s{};
  s.struct_size = sizeof s;
  s.ctx = &c;
  s.number = [](void* ctx, const char* path, double v, const char*) {
    static_cast<Collected*>(ctx)->numbers[path] = v;
  };
  s.text = [](void* ctx, const char* path, const char* v) {
    static_cast<Collected*>(ctx)->texts[path] = v;
  };
  s.curve = [](void* ctx, const char* plot, const char*, const char* label, const char*,
               const char*, size_t n, const double*, const double*, int, int) {
    static_cast<Collected*>(ctx)->curves.push_back(std::string(plot) + "/" + label + "/" +
                                                   std::to_string(n));
  };
  s.table_row = [](void* ctx, const char* table, const char*, size_t n, const char* const*,
                   const char* const* cells) {
    static_cast<Collected*>(ctx)->rows.push_back(std::string(table) + ":" + cells[0] + ":" +
                                                 std::to_string(n));
  };
  return s;
}

struct Series {
  std::vector<double> t{0.0, 0.1, 0.2, 0.3}, speed{1.0, 2.0, 3.0, 6.0};
  std::vector<const char*> names{"t", "speed_m_s"};
  std::vector<const double*> cols{t.data(), speed.data()};
  std::vector<const char*> phase_names{"ascend", "cruise"};
  std::vector<double> t0{0.0, 0.15}, t1{0.15, 0.3};
  evtol_series_view view{};
  explicit Series(bool with_t = true) {
    if (!with_t) {
      names.erase(names.begin());
      cols.erase(cols.begin());
    }
    view.struct_size = sizeof view;
    view.row_count = t.size();
    view.column_count = names.size();
    view.column_names = names.data();
    view.columns = cols.data();
    view.phase_count = 2;
    view.phase_names = phase_names.data();
    view.phase_t_start_s = t0.data();
    view.phase_t_end_s = t1.data();
  }
};

TEST_F(Instances, MetricEvaluatesAndWritesIntoTheSink) {
  auto m = reg_.create_metric(request("probe_metric", "{}", "metrics[0]"));
  EXPECT_EQ(m.required_columns(), std::vector<std::string>{"t"});
  Series s;
  Collected c;
  const auto sink = make_sink(c);
  m.evaluate(s.view, nullptr, sink);
  EXPECT_DOUBLE_EQ(c.numbers.at("overall.mean"), 3.0);
  EXPECT_DOUBLE_EQ(c.numbers.at("phases.count"), 2.0);
  EXPECT_EQ(c.numbers.count("vehicle.mass_kg"), 0u);
  EXPECT_EQ(c.texts.at("overall.column"), "speed_m_s");
  EXPECT_EQ(c.curves, std::vector<std::string>{"p1/speed_m_s/4"});
  EXPECT_EQ(c.rows, std::vector<std::string>{"t1:speed_m_s:2"});
}

TEST_F(Instances, MetricMissingRequiredColumnIsReportedBeforeEvaluating) {
  auto m = reg_.create_metric(request("probe_metric", "{}", "metrics[2]"));
  Series s(/*with_t=*/false);
  Collected c;
  const auto sink = make_sink(c);
  const std::string msg = message_of<ConfigError>([&] { m.evaluate(s.view, nullptr, sink); });
  EXPECT_THAT(msg, HasSubstr("metrics[2].type: metric 'probe_metric'"));
  EXPECT_THAT(msg, HasSubstr("needs the time-series column(s) t, which this run did not record "
                             "(recorded: speed_m_s)"));
}

TEST_F(Instances, MetricExceptionNamesTheMissingColumn) {
  auto m = reg_.create_metric(request("probe_metric", "{column: power_W}", "metrics[0]"));
  Series s;
  Collected c;
  const auto sink = make_sink(c);
  const std::string msg = message_of<RuntimeError>([&] { m.evaluate(s.view, nullptr, sink); });
  EXPECT_THAT(msg, HasSubstr("evaluate() failed: series has no column 'power_W' (columns: t, "
                             "speed_m_s)"));
}

// ------------------------------------------------------------------ the example controller
config::VehicleConfig quad() {
  config::VehicleConfig v;
  v.name = "test_quad";
  v.mass_kg = 2.0;
  v.inertia_kg_m2 = Eigen::Vector3d(0.02, 0.02, 0.04).asDiagonal();
  const double omega_hover = 400.0;
  const double A = v.mass_kg * kStandardGravity_m_s2 / (4.0 * omega_hover * omega_hover);
  for (int i = 0; i < 4; ++i) {
    config::RotorConfig r;
    r.name = "r" + std::to_string(i);
    const double a = M_PI / 4 + i * M_PI / 2;
    r.position_m = Eigen::Vector3d(0.25 * std::cos(a), 0.25 * std::sin(a), 0.0);
    r.spin_direction = i % 2 ? -1 : 1;
    r.diameter_m = 0.25;
    r.thrust_coeff_N_s2 = A;
    r.torque_coeff_N_m_s2 = A * 0.02;
    r.omega_max_rad_s = 2 * omega_hover;
    r.omega_hover_rad_s = omega_hover;
    v.rotors.push_back(r);
  }
  return v;
}

TEST(HoverHold, HoldsTheVehicleInAClosedLoop) {
  Registry reg;
  reg.scan(search_path({.cli = {}, .scenario = {}, .use_env = false, .use_default_dirs = true}));
  const config::VehicleConfig v = quad();
  auto ctl = reg.create_controller(
      request("hover_hold", "{offset_world_m: [1.0, -0.5, 1.0], yaw_rad: 0.3}"), v);
  Buffers b;
  // Rigid body driven directly by the commanded wrench (thrust along body z):
  //   m a = R e3 f − m g e3,  J ω̇ = M − ω × Jω,  q̇ = ½ q ⊗ (0, ω)   (Newton–Euler, body rates)
  Eigen::Vector3d p(0, 0, 0), vel(0, 0, 0), w(0, 0, 0);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Eigen::Matrix3d J = v.inertia_kg_m2;
  const double dt = 0.002, g = kStandardGravity_m_s2;
  auto load = [&](double t) {
    b.state.time_s = t;
    for (int i = 0; i < 3; ++i) {
      b.state.pos_world_m[i] = p[i];
      b.state.vel_world_m_s[i] = vel[i];
      b.state.omega_body_rad_s[i] = w[i];
    }
    b.state.quat_world_from_body[0] = q.w();
    b.state.quat_world_from_body[1] = q.x();
    b.state.quat_world_from_body[2] = q.y();
    b.state.quat_world_from_body[3] = q.z();
  };
  load(0.0);
  ctl.reset(b.state, b.route);
  int complete_at = -1;
  for (int k = 0; k < 6000; ++k) {  // 12 s
    load(k * dt);
    ctl.update(b.state, b.route, dt, b.cmd);
    ASSERT_EQ(b.cmd.mode, EVTOL_CMD_WRENCH);
    const Eigen::Vector3d M(b.cmd.moment_body_N_m[0], b.cmd.moment_body_N_m[1],
                            b.cmd.moment_body_N_m[2]);
    const Eigen::Vector3d acc =
        q.toRotationMatrix().col(2) * b.cmd.thrust_N / v.mass_kg - Eigen::Vector3d(0, 0, g);
    const Eigen::Vector3d wdot = J.inverse() * (M - w.cross(J * w));
    vel += acc * dt;
    p += vel * dt;
    w += wdot * dt;
    const Eigen::Quaterniond dq(0, w.x(), w.y(), w.z());
    Eigen::Quaterniond qd = q * dq;
    q.coeffs() += 0.5 * dt * qd.coeffs();
    q.normalize();
    if (b.cmd.route_complete && complete_at < 0) complete_at = k;
  }
  EXPECT_NEAR(p.x(), 1.0, 0.02);
  EXPECT_NEAR(p.y(), -0.5, 0.02);
  EXPECT_NEAR(p.z(), 1.0, 0.02);
  EXPECT_LT(vel.norm(), 0.02);
  EXPECT_NEAR(b.cmd.thrust_N, v.mass_kg * g, 0.05);  // hover thrust at rest
  const Eigen::Vector3d heading = q.toRotationMatrix().col(0);
  EXPECT_NEAR(std::atan2(heading.y(), heading.x()), 0.3, 0.01);
  EXPECT_GT(complete_at, 0);  // reached the hold point (within 0.3 m) at some time
}

TEST(HoverHold, RefusesAVehicleThatCannotHover) {
  Registry reg;
  reg.scan(search_path({.cli = {}, .scenario = {}, .use_env = false, .use_default_dirs = true}));
  config::VehicleConfig v = quad();
  for (auto& r : v.rotors) r.omega_max_rad_s = r.omega_hover_rad_s * 0.9;
  const std::string msg =
      message_of<ConfigError>([&] { (void)reg.create_controller(request("hover_hold"), v); });
  EXPECT_THAT(msg, HasSubstr("vehicle 'test_quad' cannot hover: its rotors give at most"));
}

TEST(HoverHold, VehicleDefaultsFromTheVehicleConfigAreMerged) {
  Registry reg;
  reg.scan(search_path({.cli = {}, .scenario = {}, .use_env = false, .use_default_dirs = true}));
  config::VehicleConfig v = quad();
  v.controller_defaults_yaml["hover_hold"] = "{pos_damping: 1.1, max_tilt_rad: 0.2}";
  auto ctl = reg.create_controller(request("hover_hold", "{max_tilt_rad: 0.3}"), v);
  EXPECT_THAT(ctl.params().to_yaml(), HasSubstr("pos_damping: 1.1,"));
  EXPECT_THAT(ctl.params().to_yaml(), HasSubstr("max_tilt_rad: 0.3}"));
}

}  // namespace
}  // namespace evtol::plugin
