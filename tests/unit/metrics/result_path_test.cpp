// set_json_path: the result tree evaluators address by "a.b" / "phases[1].a_v" paths.
#include <gtest/gtest.h>

#include "evtol/metrics/evaluate.hpp"

namespace {
using evtol::metrics::set_json_path;
using nlohmann::json;

TEST(ResultPath, BuildsNestedObjectsAndArrays) {
  json j = json::object();
  set_json_path(j, "overall.a_v", 0.238);
  set_json_path(j, "phases[1].name", "forward_acceleration");
  set_json_path(j, "phases[0].a_v", 0.449);
  set_json_path(j, "methods.rpm_only.phases[2].E_kWh", 0.104);
  EXPECT_DOUBLE_EQ(j["overall"]["a_v"].get<double>(), 0.238);
  ASSERT_EQ(j["phases"].size(), 2u);
  EXPECT_EQ(j["phases"][1]["name"], "forward_acceleration");
  EXPECT_DOUBLE_EQ(j["phases"][0]["a_v"].get<double>(), 0.449);
  EXPECT_TRUE(j["methods"]["rpm_only"]["phases"][0].is_null());
}

TEST(ResultPath, RejectsMalformedPaths) {
  json j = json::object();
  EXPECT_THROW(set_json_path(j, "", 1), std::invalid_argument);
  EXPECT_THROW(set_json_path(j, "a..b", 1), std::invalid_argument);
  EXPECT_THROW(set_json_path(j, "a[x]", 1), std::invalid_argument);
  EXPECT_THROW(set_json_path(j, "a[1", 1), std::invalid_argument);
  set_json_path(j, "v", 1.0);
  EXPECT_THROW(set_json_path(j, "v.w", 1), std::invalid_argument);
}

}  // namespace
