// The loader: good plugins register with their schema; broken shared objects are refused with a
// message that names the file and the reason; a broken file does not stop the others.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>

#include "evtol/plugin/sdk.hpp"
#include "plugin_test_util.hpp"

namespace evtol::plugin {
namespace {
using ::testing::AllOf;
using ::testing::HasSubstr;
using namespace evtol::plugin::testing;

const RefusedFile* refused_named(const Registry& reg, const std::string& file_name) {
  for (const auto& r : reg.refused())
    if (r.file.filename() == file_name) return &r;
  return nullptr;
}

TEST(Loader, RegistersGoodPluginsWithTheirSchema) {
  Registry reg;
  reg.scan(dirs({"good"}));
  EXPECT_TRUE(reg.refused().empty());
  const PluginInfo* p = reg.find(EVTOL_KIND_CONTROLLER, "schema_probe");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->version, "0.3.1");
  EXPECT_THAT(p->origin, HasSubstr("libevtol_controller_schema_probe.so"));
  EXPECT_EQ(p->descriptor->abi_major, EVTOL_ABI_MAJOR);
  ASSERT_EQ(p->params().size(), 7u);
  EXPECT_STREQ(p->params()[0].key, "gain_kp");
  EXPECT_EQ(p->params()[0].required, 1);
  EXPECT_EQ(p->params()[0].has_max, 1);
  EXPECT_DOUBLE_EQ(p->params()[0].max, 10.0);
  EXPECT_EQ(p->params()[3].type, EVTOL_PARAM_STRING);
  ASSERT_NE(p->params()[3].choices, nullptr);
  EXPECT_STREQ(p->params()[3].choices[1], "cruise");
  EXPECT_EQ(p->params()[3].choices[2], nullptr);
  EXPECT_DOUBLE_EQ(p->params()[4].default_vec3[2], 3.0);
  const PluginInfo* m = reg.find(EVTOL_KIND_METRIC, "probe_metric");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(reg.find(EVTOL_KIND_METRIC, "schema_probe"), nullptr);  // kinds are separate
}

TEST(Loader, WrongAbiMajorIsRefusedWithReason) {
  Registry reg;
  reg.scan(dirs({"broken"}));
  const RefusedFile* r = refused_named(reg, "libevtol_controller_bad_abi.so");
  ASSERT_NE(r, nullptr);
  EXPECT_THAT(r->reason, HasSubstr("built for plugin ABI 2.0; this engine speaks ABI 1.0"));
  EXPECT_EQ(reg.find(EVTOL_KIND_CONTROLLER, "bad_abi"), nullptr);
}

TEST(Loader, MissingEntrySymbolIsRefused) {
  Registry reg;
  reg.scan(dirs({"broken"}));
  const RefusedFile* r = refused_named(reg, "libevtol_controller_no_entry.so");
  ASSERT_NE(r, nullptr);
  EXPECT_THAT(r->reason, HasSubstr("lacks the entry symbol 'evtol_plugin_entry'"));
}

TEST(Loader, EntryReturningNullIsRefused) {
  Registry reg;
  reg.scan(dirs({"broken"}));
  const RefusedFile* r = refused_named(reg, "libevtol_controller_null_entry.so");
  ASSERT_NE(r, nullptr);
  EXPECT_THAT(r->reason, HasSubstr("evtol_plugin_entry() returned NULL"));
}

TEST(Loader, TooSmallDescriptorIsRefused) {
  Registry reg;
  reg.scan(dirs({"broken"}));
  const RefusedFile* r = refused_named(reg, "libevtol_controller_small_struct.so");
  ASSERT_NE(r, nullptr);
  EXPECT_THAT(r->reason, HasSubstr("struct_size 16 is smaller than"));
}

TEST(Loader, FileThatIsNotASharedObjectIsRefusedWithDlerror) {
  Registry reg;
  reg.scan(dirs({"broken"}));
  const RefusedFile* r = refused_named(reg, "libevtol_controller_garbage.so");
  ASSERT_NE(r, nullptr);
  EXPECT_THAT(r->reason, HasSubstr("cannot be opened: "));
  EXPECT_THAT(r->reason, HasSubstr("libevtol_controller_garbage.so"));  // dlerror names it
}

TEST(Loader, DuplicateNameIsRefusedNamingBothFiles) {
  Registry reg;
  reg.scan(dirs({"dup"}));
  ASSERT_EQ(reg.refused().size(), 1u);
  const RefusedFile& r = reg.refused()[0];
  EXPECT_EQ(r.file.filename(), "libevtol_controller_dup_b.so");
  EXPECT_THAT(r.reason, AllOf(HasSubstr("repeats controller 'dup_name', already registered from"),
                              HasSubstr("libevtol_controller_dup_a.so")));
  const PluginInfo* p = reg.find(EVTOL_KIND_CONTROLLER, "dup_name");
  ASSERT_NE(p, nullptr);
  EXPECT_THAT(p->origin, HasSubstr("dup_a"));  // the first one found keeps the name
}

TEST(Loader, GoodPluginKeepsWorkingNextToBrokenOnes) {
  Registry reg;
  reg.scan(dirs({"broken", "good"}));
  EXPECT_EQ(reg.refused().size(), 5u);
  auto ctl = reg.create_controller(request("schema_probe", "{gain_kp: 2.5}"), nullptr);
  evtol_state s{};
  s.struct_size = sizeof s;
  evtol_route_view route{};
  route.struct_size = sizeof route;
  evtol_command cmd{};
  cmd.struct_size = sizeof cmd;
  ctl.reset(s, route);
  ctl.update(s, route, 0.01, cmd);
  EXPECT_DOUBLE_EQ(cmd.thrust_N, 2.5);
}

TEST(Loader, SameFileTwiceIsNotADuplicate) {
  Registry reg;
  reg.scan(dirs({"good", "good"}));
  reg.load_file(test_plugin_dir("good") / "libevtol_controller_schema_probe.so");
  EXPECT_TRUE(reg.refused().empty());
  EXPECT_EQ(reg.plugins().size(), 3u);
}

TEST(Loader, UnknownNameListsKnownOnesAndWhereFrom) {
  Registry reg;
  reg.scan(dirs({"good", "broken"}));
  const std::string msg = message_of<ConfigError>(
      [&] { (void)reg.create_controller(request("schema_prob"), nullptr); });
  EXPECT_THAT(msg, HasSubstr("inline.yaml:3:9: error: controller.type: unknown controller "
                             "'schema_prob' (did you mean 'schema_probe'?)"));
  EXPECT_THAT(msg, HasSubstr("Detected controller plugins:"));
  EXPECT_THAT(msg, HasSubstr("thrower 1.0.0  ("));
  EXPECT_THAT(msg, HasSubstr("libevtol_controller_thrower.so)"));
  EXPECT_THAT(msg, HasSubstr("Searched:"));
  EXPECT_THAT(msg, HasSubstr("test_plugins/good  (test)"));
  EXPECT_THAT(msg, HasSubstr("Refused files:"));
  EXPECT_THAT(msg, ::testing::Not(HasSubstr("probe_metric")));  // other kind not offered
}

TEST(Loader, RequestingAPluginOfARefusedFileNamesFileAndReason) {
  Registry reg;
  reg.scan(dirs({"good", "broken"}));
  const std::string msg =
      message_of<ConfigError>([&] { (void)reg.create_controller(request("bad_abi"), nullptr); });
  EXPECT_THAT(msg, HasSubstr("controller.type: cannot use controller 'bad_abi': the file that "
                             "provides it was refused"));
  EXPECT_THAT(msg, HasSubstr("Reason: it was built for plugin ABI 2.0"));
  EXPECT_THAT(msg, HasSubstr("Requested: controller 'bad_abi'"));
  EXPECT_THAT(msg, HasSubstr("Resolved path: "));
  EXPECT_THAT(msg, HasSubstr("libevtol_controller_bad_abi.so"));
  EXPECT_THAT(msg, HasSubstr("Detected plugins:"));
  EXPECT_THAT(msg, HasSubstr("controller 'schema_probe' 0.3.1"));
}

// ------------------------------------------------------------------ search path
TEST(SearchPath, OrderIsCliScenarioEnvThenDefaultAndSkipsEmptyEntries) {
  ::setenv("EVTOL_PLUGIN_PATH", "/tmp/evtol_env_a::/tmp/evtol_env_b:", 1);
  SearchPathOptions o;
  o.cli = {"/tmp/evtol_cli"};
  o.scenario = {"/tmp/evtol_scen", "/tmp/evtol_cli"};  // duplicate dropped
  const auto dirs = search_path(o);
  ::unsetenv("EVTOL_PLUGIN_PATH");
  ASSERT_GE(dirs.size(), 5u);
  EXPECT_EQ(dirs[0].dir, "/tmp/evtol_cli");
  EXPECT_EQ(dirs[0].source, "--plugin-path");
  EXPECT_EQ(dirs[1].dir, "/tmp/evtol_scen");
  EXPECT_EQ(dirs[1].source, "scenario plugin_paths");
  EXPECT_EQ(dirs[2].dir, "/tmp/evtol_env_a");
  EXPECT_EQ(dirs[3].dir, "/tmp/evtol_env_b");
  EXPECT_EQ(dirs[3].source, "EVTOL_PLUGIN_PATH");
  // Running from the build tree: the build's plugin folder comes last, never the working dir.
  EXPECT_EQ(dirs.back().source, "build");
  EXPECT_EQ(dirs.back().dir, std::filesystem::weakly_canonical(EVTOL_PLUGIN_DIR));
  for (const auto& d : dirs) EXPECT_NE(d.dir, std::filesystem::current_path());
}

TEST(SearchPath, BuiltInPluginsAreFoundThroughTheDefaultFolder) {
  Registry reg;
  reg.scan(search_path({}));
  const PluginInfo* p = reg.find(EVTOL_KIND_CONTROLLER, "hover_hold");
  ASSERT_NE(p, nullptr);
  EXPECT_THAT(p->origin, HasSubstr("libevtol_controller_hover_hold.so"));
}

// ------------------------------------------------------------------ in-process entries, SDK checks
class DupKeys final : public sdk::Controller {
 public:
  static constexpr const char* kName = "dup_keys";
  static constexpr const char* kVersion = "1";
  static constexpr const char* kDescription = "";
  static std::vector<sdk::ParamSpec> schema() {
    return {sdk::Real("k", "", ""), sdk::Real("k", "", "")};
  }
  explicit DupKeys(const sdk::Context&) {}
  void reset(const evtol_state&, const evtol_route_view&) override {}
  void update(const evtol_state&, const evtol_route_view&, double, evtol_command&) override {}
};
class InProcess final : public sdk::MetricEvaluator {
 public:
  static constexpr const char* kName = "in_process";
  static constexpr const char* kVersion = "1";
  static constexpr const char* kDescription = "registered with add_entry";
  static std::vector<sdk::ParamSpec> schema() { return {}; }
  explicit InProcess(const sdk::Context&) {}
  void evaluate(const sdk::Series&, const sdk::Vehicle*, sdk::ResultSink& out) override {
    out.number("x", 1.0, "");
  }
};
const evtol_plugin_list* dup_keys_entry(std::uint32_t a, std::uint32_t b) {
  return sdk::detail::plugin_list<DupKeys>(a, b);
}
const evtol_plugin_list* in_process_entry(std::uint32_t a, std::uint32_t b) {
  return sdk::detail::plugin_list<InProcess>(a, b);
}

TEST(Sdk, EntryRefusesAnotherHostMajor) {
  EXPECT_EQ(in_process_entry(EVTOL_ABI_MAJOR + 1, 0), nullptr);
  ASSERT_NE(in_process_entry(EVTOL_ABI_MAJOR, 7), nullptr);  // a newer host minor is fine
  EXPECT_EQ(in_process_entry(EVTOL_ABI_MAJOR, 0)->plugins[0]->kind, EVTOL_KIND_METRIC);
}

TEST(Sdk, BrokenSchemaMakesTheEntryReturnNullAndTheRegistryRefuseIt) {
  Registry reg;
  EXPECT_FALSE(reg.add_entry(&dup_keys_entry, "dup_keys"));
  ASSERT_EQ(reg.refused().size(), 1u);
  EXPECT_THAT(reg.refused()[0].reason, HasSubstr("returned NULL"));
}

TEST(Sdk, InProcessEntryRegistersLikeAFile) {
  Registry reg;
  ASSERT_TRUE(reg.add_entry(&in_process_entry, "test"));
  const PluginInfo* p = reg.find(EVTOL_KIND_METRIC, "in_process");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->origin, "built-in: test");
  EXPECT_FALSE(reg.add_entry(&in_process_entry, "again"));  // duplicate name
  EXPECT_THAT(reg.refused().back().reason,
              HasSubstr("repeats metric 'in_process', already registered from built-in: test"));
}

}  // namespace
}  // namespace evtol::plugin
