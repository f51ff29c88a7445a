// MapReader / YamlDocument: 1-based positions, key paths, missing keys at the parent, --set.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "evtol/config/yaml_reader.hpp"

namespace evtol::config {
namespace {
using ::testing::HasSubstr;

constexpr const char* kDoc =
    "name: demo\n"                // line 1
    "mass_kg: 400\n"              // line 2
    "rotors:\n"                   // line 3
    "  - {axis: [0, 0, 1]}\n"     // line 4
    "  - {axis: [0, 0, 1]}\n"     // line 5
    "  - {axis: [0, zero, 1]}\n"  // line 6
    "nested:\n"                   // line 7
    "  inner: {x: 1}\n";          // line 8

TEST(YamlReader, PositionsAreOneBased) {
  const auto doc = YamlDocument::load_string(kDoc, "demo.yaml");
  DiagnosticList diags;
  MapReader r = doc.root_map(diags);
  const SourceLocation at = r.where("mass_kg");
  EXPECT_EQ(at.file, "demo.yaml");
  EXPECT_EQ(at.line, 2);
  EXPECT_EQ(at.column, 10);
  EXPECT_EQ(r.where("name").line, 1);
  EXPECT_EQ(r.where("name").column, 7);
}

TEST(YamlReader, MissingKeyIsReportedAtTheParentWithTheFullPath) {
  const auto doc = YamlDocument::load_string(kDoc, "demo.yaml");
  DiagnosticList diags;
  MapReader r = doc.root_map(diags);
  MapReader inner = r.map("nested").map("inner");
  double y = 0;
  EXPECT_FALSE(inner.required("y", y));
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(diags.items()[0].format(),
            "demo.yaml:8:10: error: nested.inner.y: missing required key 'y'");
}

TEST(YamlReader, ListOfMapsPathsAndElementErrors) {
  const auto doc = YamlDocument::load_string(kDoc, "demo.yaml");
  DiagnosticList diags;
  MapReader r = doc.root_map(diags);
  auto rotors = r.list_of_maps("rotors");
  ASSERT_EQ(rotors.size(), 3u);
  EXPECT_EQ(rotors[2].path("axis"), "rotors[2].axis");
  Eigen::Vector3d axis;
  EXPECT_TRUE(rotors[0].required("axis", axis));
  EXPECT_FALSE(rotors[2].required("axis", axis));
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(diags.items()[0].format(),
            "demo.yaml:6:16: error: rotors[2].axis[1]: expected a number, got 'zero'");
}

TEST(YamlReader, UnknownKeySuggestsTheClosestKnownKey) {
  const auto doc = YamlDocument::load_string("mas_kg: 3\n", "u.yaml");
  DiagnosticList diags;
  MapReader r = doc.root_map(diags);
  double m = 0;
  r.optional("mass_kg", m);
  r.finish();
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(diags.items()[0].format(),
            "u.yaml:1:1: error: mas_kg: unknown key 'mas_kg' (did you mean 'mass_kg'?); expected "
            "one of {mass_kg}");
}

TEST(YamlReader, RangeAndTypeErrors) {
  const auto doc = YamlDocument::load_string("a: -1\nb: yes please\nc: 2.5\n", "r.yaml");
  DiagnosticList diags;
  MapReader r = doc.root_map(diags);
  double a = 7;
  bool b = false;
  int c = 0;
  EXPECT_FALSE(r.required("a", a, Range::positive()));
  EXPECT_EQ(a, 7);  // unchanged on error
  EXPECT_FALSE(r.required("b", b));
  EXPECT_FALSE(r.required("c", c));
  ASSERT_EQ(diags.size(), 3u);
  EXPECT_EQ(diags.items()[0].format(), "r.yaml:1:4: error: a: must be > 0, got -1");
  EXPECT_EQ(diags.items()[1].format(),
            "r.yaml:2:4: error: b: expected true or false, got 'yes please'");
  EXPECT_EQ(diags.items()[2].format(), "r.yaml:3:4: error: c: expected an integer, got '2.5'");
}

TEST(YamlReader, SetOverridesBeforeReading) {
  auto doc = YamlDocument::load_string(kDoc, "demo.yaml");
  doc.set("mass_kg=500");
  doc.set("nested.inner.x=2.5");
  doc.set("nested.new.deep=[1, 2, 3]");
  doc.set("rotors[1].axis=[1, 0, 0]");
  DiagnosticList diags;
  MapReader r = doc.root_map(diags);
  double mass = 0;
  ASSERT_TRUE(r.required("mass_kg", mass));
  EXPECT_EQ(mass, 500);
  double x = 0;
  EXPECT_TRUE(r.map("nested").map("inner").required("x", x));
  EXPECT_EQ(x, 2.5);
  Eigen::Vector3d deep;
  EXPECT_TRUE(r.map("nested").map("new").required("deep", deep));
  EXPECT_EQ(deep, Eigen::Vector3d(1, 2, 3));
  Eigen::Vector3d axis;
  EXPECT_TRUE(r.list_of_maps("rotors")[1].required("axis", axis));
  EXPECT_EQ(axis, Eigen::Vector3d(1, 0, 0));
  EXPECT_TRUE(diags.empty());
}

TEST(YamlReader, BadOverridesNameTheOverride) {
  auto doc = YamlDocument::load_string(kDoc, "demo.yaml");
  try {
    doc.set("mass_kg");
    FAIL() << "no '=' accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--set: error: mass_kg: expected key.path=value"));
  }
  try {
    doc.set("name.first=x");
    FAIL() << "path through a scalar accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("name.first: parent is not a mapping"));
  }
  try {
    doc.set("rotors[7].axis=[0, 0, 1]");
    FAIL() << "index out of range accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("index [7] is not in a list there"));
  }
}

TEST(YamlReader, ErrorsInOverriddenValuesNameTheOverride) {
  auto doc = YamlDocument::load_string(kDoc, "demo.yaml");
  doc.set("mass_kg=-5");
  doc.set("nested.inner={x: 1, z: 2}");
  DiagnosticList diags;
  MapReader r = doc.root_map(diags);
  double mass = 0;
  EXPECT_FALSE(r.required("mass_kg", mass, Range::positive()));
  EXPECT_EQ(r.where("mass_kg").file, "--set mass_kg=-5");
  MapReader inner = r.map("nested").map("inner");
  double x = 0;
  EXPECT_TRUE(inner.required("x", x));
  inner.finish();
  double name_len = 0;
  EXPECT_FALSE(r.required("name", name_len));  // not overridden: located in the file
  ASSERT_EQ(diags.size(), 3u);
  EXPECT_EQ(diags.items()[0].format(), "--set mass_kg=-5: error: mass_kg: must be > 0, got -5");
  EXPECT_EQ(diags.items()[1].format(),
            "--set nested.inner={x: 1, z: 2}: error: nested.inner.z: unknown key 'z' (did you mean "
            "'x'?); expected "
            "one of {x}");
  EXPECT_EQ(diags.items()[2].format(), "demo.yaml:1:7: error: name: expected a number, got 'demo'");
}

TEST(YamlReader, SyntaxErrorIsLocated) {
  try {
    (void)YamlDocument::load_string("a: [1, 2\nb: 3\n", "bad.yaml");
    FAIL() << "syntax error accepted";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].where.file, "bad.yaml");
    EXPECT_GT(e.diagnostics()[0].where.line, 0);
    EXPECT_THAT(e.what(), HasSubstr("YAML syntax error"));
  }
}

TEST(YamlReader, EnumsAndDidYouMean) {
  const auto doc = YamlDocument::load_string("spin: cww\n", "e.yaml");
  DiagnosticList diags;
  MapReader r = doc.root_map(diags);
  std::string spin;
  EXPECT_FALSE(r.required_enum("spin", spin, {"ccw", "cw"}));
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_THAT(diags.items()[0].format(),
              HasSubstr("e.yaml:1:7: error: spin: expected one of {ccw, cw}, got 'cww'"));
  EXPECT_EQ(did_you_mean("omega_max", {"omega_max_rad_s", "omega_min_rad_s"}), "");
  EXPECT_EQ(did_you_mean("mass_kgg", {"mass_kg", "name"}), "mass_kg");
}

}  // namespace
}  // namespace evtol::config
