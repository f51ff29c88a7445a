// `evtolsim plugins`: lists what the loader found with parameter schemas, and every refused
// file with its reason.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>

namespace {
using ::testing::HasSubstr;
using ::testing::Not;

struct Result {
  int rc = -1;
  std::string out;
};

Result cli(const std::string& args) {
  Result r;
  FILE* p = ::popen((std::string("'") + EVTOL_CLI + "' " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int status = ::pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const std::string kGood = std::string("'") + EVTOL_BINARY_DIR + "/test_plugins/good'";
const std::string kBroken = std::string("'") + EVTOL_BINARY_DIR + "/test_plugins/broken'";

TEST(PluginsCommand, ListsPluginsWithSchemasAndRefusedFilesWithReasons) {
  const Result r = cli("plugins --path " + kGood + " --path " + kBroken);
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("test_plugins/good  (--path)"));
  EXPECT_THAT(r.out, HasSubstr("controller schema_probe 0.3.1"));
  EXPECT_THAT(r.out, HasSubstr("libevtol_controller_schema_probe.so"));
  EXPECT_THAT(r.out, HasSubstr("test plugin: one parameter of every type"));
  // Schema table: key, type, unit, range, default, doc.
  EXPECT_THAT(r.out, ::testing::ContainsRegex(
                         "gain_kp +real +1/s\\^2 +\\[0, 10\\] +\\(required\\) +position gain"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("mode +string +\\{hover, cruise\\} +\"hover\""));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("offset_m +vec3 +m +\\[-100, 100\\] +\\[1, 2, 3\\]"));
  EXPECT_THAT(r.out, HasSubstr("metric probe_metric 2.0.0"));
  // The built-in example comes from the build's plugin folder.
  EXPECT_THAT(r.out, HasSubstr("controller hover_hold 1.0.0"));
  EXPECT_THAT(r.out, HasSubstr("(build)"));
  EXPECT_THAT(r.out, HasSubstr("Refused files: 5"));
  EXPECT_THAT(r.out,
              HasSubstr("libevtol_controller_bad_abi.so\n    Reason: it was built for plugin "
                        "ABI 2.0; this engine speaks ABI 1.0"));
  EXPECT_THAT(r.out, HasSubstr("libevtol_controller_no_entry.so\n    Reason: it lacks the entry "
                               "symbol 'evtol_plugin_entry'"));
}

TEST(PluginsCommand, FiltersByKindAndName) {
  const Result r = cli("plugins --only-paths --path " + kGood + " --kind metric");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("metric probe_metric"));
  EXPECT_THAT(r.out, Not(HasSubstr("controller schema_probe")));
  EXPECT_THAT(r.out, Not(HasSubstr("hover_hold")));
  const Result none = cli("plugins --only-paths --path " + kGood + " --name nope");
  EXPECT_EQ(none.rc, 1);
  EXPECT_THAT(none.out, HasSubstr("no plugin named 'nope' was found"));
}

TEST(PluginsCommand, HelpExplainsTheSearchPath) {
  const Result r = cli("plugins --help");
  EXPECT_EQ(r.rc, 0);
  EXPECT_THAT(r.out, HasSubstr("--path"));
  EXPECT_THAT(r.out, HasSubstr("EVTOL_PLUGIN_PATH"));
  EXPECT_THAT(r.out, HasSubstr("never searched implicitly"));
}

TEST(PluginsCommand, BadKindIsAUsageError) {
  const Result r = cli("plugins --kind sensor");
  EXPECT_NE(r.rc, 0);
  EXPECT_THAT(r.out, HasSubstr("--kind"));
}

}  // namespace
