// End to end: `evtolsim metrics` (the built CLI and the built evaluator .so files) on a synthetic
// four-phase flight CSV writes metrics.json with every evaluator, report.md with the paper-style
// tables and the PNG plots; `evtolsim compare` of two such runs writes the side-by-side report.
// Bad input exits 2 with the file, line, column and row in the message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "unit/metrics/synthetic_flight.hpp"

namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Each test gets its own folder: CTest runs every test case as its own process, in parallel.
fs::path test_root() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return fs::path(EVTOL_BINARY_DIR) / "test_out" / "metrics_cli" / info->name();
}
const fs::path kVehicle = fs::path(EVTOL_TEST_DATA_DIR) / "metrics" / "quad.yaml";

struct Result {
  int status;
  std::string output;
};
Result sh(const std::string& cmd) {
  Result r{0, ""};
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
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
std::string cli() {
  return std::string("'") + EVTOL_CLI + "' --log-level warn";
}

class MetricsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = test_root();
    fs::remove_all(root_);
    evtol::metrics::testing::SyntheticOptions o;
    evtol::metrics::testing::write_csv(evtol::metrics::testing::synthetic_flight(o), root_ / "a" / "timeseries.csv");
    o.vib_amp_m_s2 = 0.5;  // a rougher second "vehicle": vertical 4 Hz vibration
    o.torque_factor = 1.6;
    evtol::metrics::testing::write_csv(evtol::metrics::testing::synthetic_flight(o), root_ / "b" / "timeseries.csv");
  }
  fs::path root_;
  static std::string plugin_path() { return std::string(" --plugin-path '") + EVTOL_PLUGIN_DIR + "'"; }
};

TEST_F(MetricsCli, WritesMetricsJsonReportAndPlots) {
  const fs::path out = root_ / "a";
  const auto r = sh(cli() + " metrics '" + (out / "timeseries.csv").string() + "' --vehicle '" +
                    kVehicle.string() + "' --out '" + out.string() + "'" + plugin_path());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(slurp(out / "metrics.json"));
  for (const char* m : {"maneuverability", "responsiveness", "efficiency", "smoothness"})
    ASSERT_TRUE(j.contains(m)) << m;
  EXPECT_EQ(j["phases"].size(), 4u);
  EXPECT_TRUE(j["smoothness"]["overall"]["a_v"].is_number());
  EXPECT_TRUE(j["smoothness"]["overall"]["class"].is_string());
  EXPECT_EQ(j["smoothness"]["phases"].size(), 4u);
  for (const char* k : {"rpm_only", "aero_torque", "with_inertia"})
    EXPECT_TRUE(j["efficiency"]["methods"][k]["total_kWh"].is_number()) << k;
  EXPECT_EQ(j["units"]["smoothness"]["overall.a_v"], "m/s^2");
  std::printf("a_v overall %.4g m/s² (%s), E aero %.4g kWh\n",
              j["smoothness"]["overall"]["a_v"].get<double>(),
              j["smoothness"]["overall"]["class"].get<std::string>().c_str(),
              j["efficiency"]["methods"]["aero_torque"]["total_kWh"].get<double>());
  const std::string md = slurp(out / "report.md");
  EXPECT_THAT(md, HasSubstr("Ride smoothness (ISO 2631-1"));
  EXPECT_THAT(md, HasSubstr("| Aerodynamic load torque |"));
  EXPECT_THAT(md, HasSubstr("Maneuverability h"));
  EXPECT_THAT(md, HasSubstr("Responsiveness by cross-correlation"));
  for (const char* png : {"trajectory", "velocity", "attitude", "lateral_error",
                          "maneuverability_h", "efficiency_energy", "smoothness_weighted_acceleration",
                          "responsiveness_bode"}) {
    const fs::path f = out / "plots" / (std::string(png) + ".png");
    ASSERT_TRUE(fs::exists(f)) << f;
    EXPECT_GT(fs::file_size(f), 5000u) << f;
    EXPECT_THAT(md, HasSubstr("plots/" + std::string(png) + ".png"));
  }
}

TEST_F(MetricsCli, CompareWritesSideBySideTablesAndOverlays) {
  for (const char* d : {"a", "b"}) {
    const fs::path out = root_ / d;
    if (fs::exists(out / "metrics.json")) continue;
    const auto r = sh(cli() + " metrics '" + (out / "timeseries.csv").string() + "' --vehicle '" +
                      kVehicle.string() + "' --out '" + out.string() + "'" + plugin_path());
    ASSERT_EQ(r.status, 0) << r.output;
  }
  const fs::path out = root_ / "compare";
  const auto r = sh(cli() + " compare '" + (root_ / "a").string() + "' '" + (root_ / "b").string() +
                    "' --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string md = slurp(out / "report.md");
  EXPECT_THAT(md, HasSubstr("ratio 2/1"));
  EXPECT_THAT(md, HasSubstr("per_passenger_kWh"));
  const auto j = nlohmann::json::parse(slurp(out / "compare.json"));
  const auto& row = j["efficiency"]["methods.aero_torque.total_kWh"];
  ASSERT_EQ(row.size(), 2u);
  std::printf("E aero a %.5g kWh, b %.5g kWh (ratio %.4f)\n", row[0].get<double>(), row[1].get<double>(),
              row[1].get<double>() / row[0].get<double>());
  EXPECT_NEAR(row[1].get<double>() / row[0].get<double>(), 1.6 / 1.3, 1e-6);
  const auto& av = j["smoothness"]["overall.a_v"];
  EXPECT_GT(av[1].get<double>(), av[0].get<double>());
  EXPECT_TRUE(fs::exists(out / "plots" / "trajectory.png"));
  EXPECT_TRUE(fs::exists(out / "plots" / "smoothness_weighted_acceleration.png"));
}

TEST_F(MetricsCli, ExternalLogWithColumnMappingAndOnePhase) {
  // A log from "another simulator": other column names, no phase column, only what
  // smoothness needs.
  const fs::path csv = root_ / "ext" / "log.csv";
  fs::create_directories(csv.parent_path());
  {
    std::ofstream o(csv);
    o << "time_s,acc_fwd,acc_left,acc_up\n";
    for (int k = 0; k <= 2000; ++k)
      o << k / 500.0 << "," << 0.2 * std::sin(2 * 3.141592653589793 * 2.0 * k / 500.0) << ",0,9.81\n";
  }
  const auto r = sh(cli() + " metrics '" + csv.string() +
                    "' --metrics smoothness --columns t=time_s,fx_body=acc_fwd,fy_body=acc_left,"
                    "fz_body=acc_up --out '" + (root_ / "ext").string() + "'" + plugin_path());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(slurp(root_ / "ext" / "metrics.json"));
  EXPECT_EQ(j["phases"].size(), 1u);
  EXPECT_GT(j["smoothness"]["overall"]["a_wx"].get<double>(), 0.05);
  EXPECT_FALSE(j.contains("efficiency"));
}

TEST_F(MetricsCli, BadInputExitsTwoWithLocation) {
  const auto r = sh(cli() + " metrics '" + (fs::path(EVTOL_TEST_DATA_DIR) / "metrics" / "nan_value.csv").string() +
                    "' --out '" + (root_ / "bad").string() + "'" + plugin_path());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("nan_value.csv:4:8"));
  EXPECT_THAT(r.output, HasSubstr("column 'vx', row 3"));
  const auto r2 = sh(cli() + " metrics '" + (root_ / "a" / "timeseries.csv").string() +
                     "' --metrics smoothnes --out '" + (root_ / "bad").string() + "'" + plugin_path());
  EXPECT_EQ(r2.status, 2) << r2.output;
  EXPECT_THAT(r2.output, HasSubstr("smoothness"));  // did-you-mean
  const auto r3 = sh(cli() + " metrics '" + (root_ / "a" / "timeseries.csv").string() +
                     "' --metrics smoothness --set smoothness.k_q=1 --out '" + (root_ / "bad").string() + "'" +
                     plugin_path());
  EXPECT_EQ(r3.status, 2) << r3.output;
  EXPECT_THAT(r3.output, HasSubstr("k_q"));
}

}  // namespace
