// Parameter validation against a plugin's schema: the same located errors as every other input,
// pointing into the scenario file (and the vehicle file for vehicle defaults).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "plugin_test_util.hpp"

namespace evtol::plugin {
namespace {
using ::testing::HasSubstr;
using ::testing::Not;
using namespace evtol::plugin::testing;

class Params : public ::testing::Test {
 protected:
  void SetUp() override { reg_.scan(dirs({"good"})); }
  const PluginInfo& probe() const { return *reg_.find(EVTOL_KIND_CONTROLLER, "schema_probe"); }
  Registry reg_;
  TempDir tmp_;
};

TEST_F(Params, BlockStyleErrorsPointIntoTheScenarioFile) {
  const auto file = tmp_.write("scenario.yaml",
                               "name: t\n"
                               "controller:\n"
                               "  type: schema_probe\n"
                               "  params:\n"
                               "    gain_kp: 12.0\n"
                               "    stagez: 3\n"
                               "    use_feedforward: maybe\n"
                               "    mode: cruse\n"
                               "    offset_m: [1, 2]\n"
                               "    weights: [1, -2]\n");
  const auto req = request_from_file(file, "controller");
  const std::string msg = message_of<ConfigError>([&] { (void)reg_.resolve_params(probe(), req); });
  const std::string f = file.string();
  EXPECT_THAT(msg, HasSubstr(f + ":5:14: error: controller.params.gain_kp: must be <= 10, got 12"));
  EXPECT_THAT(msg, HasSubstr(f + ":6:5: error: controller.params.stagez: parameter of controller "
                                 "'schema_probe': unknown key 'stagez' (did you mean 'stages'?)"));
  EXPECT_THAT(msg, HasSubstr(f + ":7:22: error: controller.params.use_feedforward: expected true "
                                 "or false, got 'maybe'"));
  EXPECT_THAT(msg, HasSubstr(f + ":8:11: error: controller.params.mode: expected one of {hover, "
                                 "cruise}, got 'cruse' (did you mean 'cruise'?)"));
  EXPECT_THAT(msg, HasSubstr(f + ":9:15: error: controller.params.offset_m: expected a 3-element "
                                 "list [x, y, z], got a 2-element list"));
  EXPECT_THAT(msg,
              HasSubstr(f + ":10:18: error: controller.params.weights[1]: must be >= 0, got -2"));
  EXPECT_THAT(msg, Not(HasSubstr("--set")));
}

TEST_F(Params, FlowStyleInAMetricsListPointsIntoTheScenarioFile) {
  reg_.scan(dirs({"good"}));
  const auto file = tmp_.write("s.yaml",
                               "controller: {type: thrower}\n"
                               "metrics:\n"
                               "  - {type: probe_metric}\n"
                               "  - type: schema_probe\n"
                               "    params: {gain_kp: 1, stages: 2.5, lookahed_m: 3}\n");
  const auto req = request_from_file(file, "metrics[1]");
  const std::string msg = message_of<ConfigError>([&] { (void)reg_.resolve_params(probe(), req); });
  EXPECT_THAT(msg,
              HasSubstr(file.string() +
                        ":5:34: error: metrics[1].params.stages: expected an integer, got '2.5'"));
  EXPECT_THAT(msg, HasSubstr(file.string() + ":5:39: error: metrics[1].params.lookahed_m: "
                                             "parameter of controller 'schema_probe': unknown key "
                                             "'lookahed_m' (did you mean 'lookahead_m'?)"));
}

TEST_F(Params, MissingRequiredNamesTypeUnitAndDocAtTheParamsMapping) {
  const auto file = tmp_.write("s.yaml",
                               "controller:\n"
                               "  type: schema_probe\n"
                               "  params:\n"
                               "    stages: 3\n");
  const auto req = request_from_file(file, "controller");
  const std::string msg = message_of<ConfigError>([&] { (void)reg_.resolve_params(probe(), req); });
  EXPECT_THAT(msg, HasSubstr(file.string() + ":4:5: error: controller.params.gain_kp: missing "
                                             "required parameter 'gain_kp' of controller "
                                             "'schema_probe' (real, 1/s^2: position gain)"));
}

TEST_F(Params, MissingParamsMappingReportsAtTheType) {
  const auto file = tmp_.write("s.yaml", "controller:\n  type: schema_probe\n");
  const auto req = request_from_file(file, "controller");
  const std::string msg = message_of<ConfigError>([&] { (void)reg_.resolve_params(probe(), req); });
  EXPECT_THAT(msg, HasSubstr(file.string() + ":2:3: error: controller.params.gain_kp: missing "
                                             "required parameter 'gain_kp'"));
}

TEST_F(Params, OverriddenValueIsReportedAtTheParamsMappingAndSaysSo) {
  const auto file = tmp_.write("s.yaml",
                               "controller:\n"
                               "  type: schema_probe\n"
                               "  params:\n"
                               "    gain_kp: 3\n"
                               "    stages: 9\n");
  auto req = request_from_file(file, "controller");
  req.params_yaml = "gain_kp: 30\nstages: 9\n";  // as after --set controller.params.gain_kp=30
  const std::string msg = message_of<ConfigError>([&] { (void)reg_.resolve_params(probe(), req); });
  EXPECT_THAT(msg, HasSubstr(file.string() + ":4:5: error: controller.params.gain_kp: must be <= "
                                             "10, got 30 (value from a --set override"));
  EXPECT_THAT(msg, HasSubstr(file.string() + ":5:13: error: controller.params.stages: must be <= "
                                             "5, got 9"));
}

TEST_F(Params, DefaultsFilledAndValuesReachThePlugin) {
  auto ctl = reg_.create_controller(
      request("schema_probe", "{gain_kp: 4.5, mode: cruise, weights: [0.5, 1.5, 2]}"), nullptr);
  evtol_state s{};
  s.struct_size = sizeof s;
  evtol_route_view route{};
  route.struct_size = sizeof route;
  evtol_command cmd{};
  cmd.struct_size = sizeof cmd;
  ctl.update(s, route, 0.02, cmd);
  EXPECT_DOUBLE_EQ(cmd.thrust_N, 4.5);
  EXPECT_DOUBLE_EQ(cmd.moment_body_N_m[0], 2.0);  // stages default
  EXPECT_DOUBLE_EQ(cmd.moment_body_N_m[1], 1.0);  // use_feedforward default true
  EXPECT_DOUBLE_EQ(cmd.moment_body_N_m[2], 1.0);  // mode cruise
  EXPECT_DOUBLE_EQ(cmd.target_world_m[0], 1.0);   // offset_m default
  EXPECT_DOUBLE_EQ(cmd.target_world_m[2], 3.0);
  EXPECT_DOUBLE_EQ(cmd.accel_target_world_m_s2[0], 4.0);  // sum of weights
  EXPECT_DOUBLE_EQ(cmd.accel_target_world_m_s2[1], 3.0);
  EXPECT_DOUBLE_EQ(cmd.accel_target_world_m_s2[2], 1.5);  // lookahead default
  EXPECT_DOUBLE_EQ(cmd.attitude_target_rpy_rad[0], 0.02);
  EXPECT_EQ(cmd.route_complete, 0);  // lookahead_m not set by the user
  EXPECT_EQ(ctl.params().to_yaml(),
            "{gain_kp: 4.5, stages: 2, use_feedforward: true, mode: \"cruise\", offset_m: [1, 2, "
            "3], weights: [0.5, 1.5, 2], lookahead_m: 1.5}");
}

TEST_F(Params, VehicleDefaultsMergeUnderScenarioParams) {
  const auto vehicle = tmp_.write("vehicle.yaml",
                                  "name: v\n"
                                  "controller_defaults:\n"
                                  "  schema_probe:\n"
                                  "    gain_kp: 3\n"
                                  "    stages: 4\n");
  const auto req = request("schema_probe", "{stages: 5}");
  auto params =
      reg_.resolve_params(probe(), req, ParamDefaults{"gain_kp: 3\nstages: 4\n", vehicle});
  EXPECT_THAT(params->to_yaml(), HasSubstr("{gain_kp: 3, stages: 5,"));
}

TEST_F(Params, BadVehicleDefaultIsLocatedInTheVehicleFile) {
  const auto vehicle = tmp_.write("vehicle.yaml",
                                  "name: v\n"
                                  "controller_defaults:\n"
                                  "  schema_probe:\n"
                                  "    gain_kp: -1\n"
                                  "    stagess: 4\n");
  const auto req = request("schema_probe", "{}");
  const std::string msg = message_of<ConfigError>([&] {
    (void)reg_.resolve_params(probe(), req, ParamDefaults{"gain_kp: -1\nstagess: 4\n", vehicle});
  });
  EXPECT_THAT(msg, HasSubstr(vehicle.string() + ":4:14: error: controller_defaults.schema_probe."
                                                "gain_kp: must be >= 0, got -1"));
  EXPECT_THAT(msg, HasSubstr(vehicle.string() + ":5:5: error: controller_defaults.schema_probe."
                                                "stagess: parameter of controller 'schema_probe': "
                                                "unknown key 'stagess' (did you mean 'stages'?)"));
}

TEST_F(Params, NonMappingParamsAreRejected) {
  const std::string msg = message_of<ConfigError>(
      [&] { (void)reg_.resolve_params(probe(), request("schema_probe", "[1, 2]")); });
  EXPECT_THAT(msg, HasSubstr("inline.yaml:3:9: error: controller.params: expected a mapping of "
                             "parameters (key: value)"));
}

TEST_F(Params, AllErrorsAreCollectedNotJustTheFirst) {
  try {
    (void)reg_.resolve_params(probe(),
                              request("schema_probe", "{gain_kp: x, stages: 0, mode: 1, foo: 2}"));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.diagnostics().size(), 4u) << e.what();
  }
}

}  // namespace
}  // namespace evtol::plugin
