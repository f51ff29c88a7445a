// `evtolsim validate` end to end: the shipped vehicles, routes and scenarios pass; the broken set
// under tests/data/config/broken/ fails with every error of every file listed and exit status 2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Result {
  int status = -1;
  std::string output;  ///< stdout and stderr together
};

Result run_validate(const std::vector<fs::path>& files, const std::string& extra = "") {
  std::string cmd = std::string("'") + EVTOL_CLI + "' validate" + extra;
  for (const auto& f : files) cmd += " '" + f.string() + "'";
  cmd += " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

std::vector<fs::path> yaml_files(const fs::path& dir, bool recursive) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  auto take = [&](const fs::directory_entry& e) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") out.push_back(e.path());
  };
  if (recursive) {
    for (const auto& e : fs::recursive_directory_iterator(dir)) take(e);
  } else {
    for (const auto& e : fs::directory_iterator(dir)) take(e);
  }
  std::sort(out.begin(), out.end());
  return out;
}

const fs::path kSource(EVTOL_SOURCE_DIR);
const fs::path kData = fs::path(EVTOL_TEST_DATA_DIR) / "config";

TEST(ValidateCli, ShippedInputsAreValid) {
  std::vector<fs::path> files;
  if (fs::is_directory(kSource / "vehicles")) {
    for (const auto& e : fs::directory_iterator(kSource / "vehicles"))
      if (fs::exists(e.path() / "vehicle.yaml")) files.push_back(e.path() / "vehicle.yaml");
  }
  for (const auto& f : yaml_files(kSource / "routes", false)) files.push_back(f);
  for (const auto& f : yaml_files(kSource / "scenarios", true)) files.push_back(f);
  ASSERT_FALSE(files.empty());
  // The paper's route is always there (this test's own subject).
  ASSERT_NE(std::find(files.begin(), files.end(), kSource / "routes/four_phase.yaml"), files.end());
  const Result r = run_validate(files);
  EXPECT_EQ(r.status, 0) << r.output;
  for (const auto& f : files) EXPECT_THAT(r.output, HasSubstr("OK " + f.string() + " (")) << f;
}

TEST(ValidateCli, OwnValidInputsAreValidWithTheirKinds) {
  const Result r = run_validate(
      {kData / "valid/vehicle.yaml", kData / "valid/route.yaml", kData / "valid/scenario.yaml"});
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("OK " + (kData / "valid/vehicle.yaml").string() + " (vehicle)"));
  EXPECT_THAT(r.output, HasSubstr("OK " + (kData / "valid/route.yaml").string() + " (route)"));
  EXPECT_THAT(r.output,
              HasSubstr("OK " + (kData / "valid/scenario.yaml").string() + " (scenario)"));
}

TEST(ValidateCli, BrokenSetFailsWithEveryErrorListed) {
  const auto files = yaml_files(kData / "broken", false);
  ASSERT_GE(files.size(), 30u);
  // A valid file in the middle must not hide the errors of the files after it.
  std::vector<fs::path> args = files;
  args.insert(args.begin() + 3, kData / "valid/route.yaml");
  const Result r = run_validate(args);
  EXPECT_EQ(r.status, 2) << r.output;
  for (const auto& f : files) EXPECT_THAT(r.output, HasSubstr("FAILED " + f.string())) << f;
  EXPECT_THAT(r.output, HasSubstr("OK " + (kData / "valid/route.yaml").string() + " (route)"));
  EXPECT_THAT(r.output, HasSubstr(std::to_string(files.size()) + " of " +
                                  std::to_string(args.size()) + " files failed validation"));
  // All errors of one file, not just the first (vehicle_wrong_type.yaml has three).
  const std::string wrong = (kData / "broken/vehicle_wrong_type.yaml").string();
  EXPECT_THAT(r.output, HasSubstr("FAILED " + wrong + " (vehicle): 3 errors"));
  EXPECT_THAT(r.output, HasSubstr(wrong + ":3:10: error: mass_kg: expected a number, got 'heavy'"));
  EXPECT_THAT(r.output, HasSubstr(wrong + ":5:7: error: cg_m: expected a 3-element list"));
  EXPECT_THAT(r.output, HasSubstr(wrong + ":6:13: error: passengers: expected an integer"));
  EXPECT_THAT(r.output, HasSubstr("(did you mean 'mass_kg'?)"));
  EXPECT_THAT(r.output, HasSubstr("hover is unreachable"));
  EXPECT_THAT(r.output, HasSubstr("YAML syntax error"));
}

TEST(ValidateCli, ErrorsOfOneFileAreInLineOrder) {
  const std::string f = (kData / "broken/vehicle_unknown_key.yaml").string();
  const Result r = run_validate({f});
  EXPECT_EQ(r.status, 2);
  const auto missing = r.output.find(f + ":2:1: error: mass_kg: missing required key");
  const auto unknown = r.output.find(f + ":3:1: error: mas_kg: unknown key");
  ASSERT_NE(missing, std::string::npos) << r.output;
  ASSERT_NE(unknown, std::string::npos) << r.output;
  EXPECT_LT(missing, unknown);
}

TEST(ValidateCli, OverridesAndKinds) {
  const fs::path scenario = kData / "valid/scenario.yaml";
  const Result bad = run_validate({scenario}, " --set time.t_end_s=-3");
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.output, HasSubstr("time.t_end_s: must be > 0, got -3"));
  const Result forced = run_validate({kData / "valid/route.yaml"}, " --kind vehicle");
  EXPECT_EQ(forced.status, 2);
  EXPECT_THAT(forced.output, HasSubstr("missing required key 'mass_kg'"));
}

#if __has_include("evtol/plugin/registry.hpp")
TEST(ValidateCli, CheckPluginsLooksUpTheScenariosPlugins) {
  const Result r = run_validate({kData / "valid/scenario.yaml"},
                                " --check-plugins --set controller.type=no_such_controller_xyz");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--set controller.type=no_such_controller_xyz: error: "
                                  "controller.type: unknown controller 'no_such_controller_xyz'"));
  // Without the flag only the input files themselves are checked.
  EXPECT_EQ(run_validate({kData / "valid/scenario.yaml"}).status, 0);
}
#endif

TEST(ValidateCli, FlowCasesUnknownKindsAndMissingFiles) {
  const fs::path dir = fs::temp_directory_path() / "evtol_validate_cli";
  fs::create_directories(dir);
  std::ofstream(dir / "case.yaml") << "flow: {mach: 0.1}\n";
  std::ofstream(dir / "other.yaml") << "colour: blue\n";
  const Result r = run_validate({dir / "case.yaml", dir / "other.yaml", dir / "absent.yaml"});
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("OK " + (dir / "case.yaml").string() +
                                  " (flow case: validated by `evtolsim flow`)"));
  EXPECT_THAT(r.output, HasSubstr((dir / "other.yaml").string() +
                                  ":1:1: error: cannot tell what kind of input this is"));
  EXPECT_THAT(r.output, HasSubstr((dir / "absent.yaml").string() + ": error: file not found"));
  fs::remove_all(dir);
}

}  // namespace
