// A new vehicle made only by copying a vehicle folder and changing its YAML flies the route
// with the installed controller plugins: nothing is recompiled (issue 2, "Done when").
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

struct Result {
  int status;
  std::string output;
};

Result sh(const std::string& cmd) {
  Result r{0, {}};
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string slurp(const fs::path& f) {
  std::ifstream i(f);
  std::stringstream s;
  s << i.rdbuf();
  return s.str();
}

void spit(const fs::path& f, const std::string& text) {
  std::ofstream o(f);
  o << text;
}

class NewVehicle : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(EVTOL_BINARY_DIR) / "test_out" / "new_vehicle" /
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(root_);
    fs::create_directories(root_);
    // Copy the shipped Octorotor folder and make it a different, heavier-loaded vehicle:
    // renamed, 40 kg lighter (360 kg) and seating two.
    fs::copy(fs::path(EVTOL_SOURCE_DIR) / "vehicles" / "octorotor", root_ / "my_octo",
             fs::copy_options::recursive);
    std::string y = slurp(root_ / "my_octo" / "vehicle.yaml");
    y = std::regex_replace(y, std::regex("^name: octorotor", std::regex::multiline), "name: my_octo");
    y = std::regex_replace(y, std::regex("^mass_kg: 400", std::regex::multiline), "mass_kg: 360");
    y = std::regex_replace(y, std::regex("^passengers: 1", std::regex::multiline), "passengers: 2");
    spit(root_ / "my_octo" / "vehicle.yaml", y);
    const fs::path route = fs::path(EVTOL_SOURCE_DIR) / "routes" / "four_phase.yaml";
    spit(root_ / "scenario.yaml",
         "name: my_octo_route\n"
         "vehicle: my_octo/vehicle.yaml\n"
         "route: " + route.string() + "\n"
         "controller: {type: pid_lookahead}\n"
         "aero: {type: rpm}\n"
         "time: {dt_s: 0.001, record_dt_s: 0.002, t_end_s: 60}\n"
         "metrics: [{type: efficiency}]\n");
  }
  fs::path root_;
};

TEST_F(NewVehicle, CopiedFolderWithEditedYamlValidatesAndFliesTheRoute) {
  const std::string cli = std::string("'") + EVTOL_CLI + "' --log-level warn";
  const auto v = sh(cli + " validate '" + (root_ / "my_octo" / "vehicle.yaml").string() + "' '" +
                    (root_ / "scenario.yaml").string() + "'");
  ASSERT_EQ(v.status, 0) << v.output;
  const fs::path out = root_ / "run";
  const auto r = sh(cli + " run '" + (root_ / "scenario.yaml").string() + "' --out '" +
                    out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto run = nlohmann::json::parse(slurp(out / "run.json"));
  EXPECT_TRUE(run["completed"].get<bool>());
  EXPECT_LT(run["final_position_error_m"].get<double>(), 0.3);
  EXPECT_THAT(slurp(out / "scenario.resolved.yaml"), HasSubstr("my_octo"));
  const auto m = nlohmann::json::parse(slurp(out / "metrics.json"));
  const double e = m["efficiency"]["methods"]["rpm_only"]["total_kWh"].get<double>();
  const double e_pp = m["efficiency"]["methods"]["rpm_only"]["per_passenger_kWh"].get<double>();
  std::printf("my_octo (360 kg, 2 passengers): route %.2f s, E %.4f kWh, %.4f kWh/passenger\n",
              run["duration_s"].get<double>(), e, e_pp);
  EXPECT_NEAR(e_pp, e / 2.0, 1e-9);  // the edited passenger count reached the metric
}

TEST_F(NewVehicle, ABrokenEditIsRefusedWithItsLocation) {
  std::string y = slurp(root_ / "my_octo" / "vehicle.yaml");
  y = std::regex_replace(y, std::regex("^mass_kg: 360", std::regex::multiline), "mass_kg: -5");
  spit(root_ / "my_octo" / "vehicle.yaml", y);
  const auto r = sh(std::string("'") + EVTOL_CLI + "' validate '" +
                    (root_ / "my_octo" / "vehicle.yaml").string() + "'");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("vehicle.yaml:"));
  EXPECT_THAT(r.output, HasSubstr("mass_kg"));
}

}  // namespace
