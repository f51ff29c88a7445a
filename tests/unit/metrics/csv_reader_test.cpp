// The time-series CSV reader: located errors (file:line, column, row) for missing columns,
// non-monotonic time, NaN, bad numbers, ragged rows and too-short records; column mapping.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "evtol/core/error.hpp"
#include "evtol/metrics/timeseries.hpp"

namespace {
using evtol::ConfigError;
using evtol::metrics::parse_column_map;
using evtol::metrics::read_timeseries_csv;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

const fs::path kData = fs::path(EVTOL_TEST_DATA_DIR) / "metrics";

std::string error_of(const fs::path& file, const evtol::metrics::ColumnMap& map = {}) {
  try {
    (void)read_timeseries_csv(file, map);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CsvReader, NonMonotonicTimeNamesColumnRowAndLine) {
  const std::string m = error_of(kData / "nonmonotonic_t.csv");
  EXPECT_THAT(m, HasSubstr("nonmonotonic_t.csv:6:"));
  EXPECT_THAT(m, HasSubstr("column 't', row 4"));
  EXPECT_THAT(m, HasSubstr("strictly increasing"));
}

TEST(CsvReader, NanNamesColumnRowAndLine) {
  const std::string m = error_of(kData / "nan_value.csv");
  EXPECT_THAT(m, HasSubstr("nan_value.csv:4:8"));
  EXPECT_THAT(m, HasSubstr("column 'vx', row 3"));
  EXPECT_THAT(m, HasSubstr("NaN"));
}

TEST(CsvReader, MissingTimeColumnListsColumnsAndSuggestsMapping) {
  const std::string m = error_of(kData / "missing_t.csv");
  EXPECT_THAT(m, HasSubstr("missing time column 't'"));
  EXPECT_THAT(m, HasSubstr("time, x, vx"));
  EXPECT_THAT(m, HasSubstr("--columns t=NAME"));
}

TEST(CsvReader, ColumnMappingRenamesSoTheLogCanBeScored) {
  const auto ts = read_timeseries_csv(kData / "missing_t.csv", parse_column_map("t=time"));
  ASSERT_NE(ts.find("t"), nullptr);
  EXPECT_EQ(ts.rows(), 9u);
  EXPECT_DOUBLE_EQ(ts.column("t")[2], 0.02);
  ASSERT_EQ(ts.phases.size(), 1u);  // no phase column: one phase over the record
  EXPECT_EQ(ts.phases[0].name, "all");
  EXPECT_DOUBLE_EQ(ts.phases[0].t_end_s, 0.08);
}

TEST(CsvReader, MappingToAbsentColumnIsAnError) {
  const std::string m = error_of(kData / "missing_t.csv", parse_column_map("t=time_s"));
  EXPECT_THAT(m, HasSubstr("maps 't' to the file's column 'time_s', which does not exist"));
}

TEST(CsvReader, MalformedMappingIsAnError) {
  try {
    (void)parse_column_map("t=time,vx");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'vx' is not of the form new=old"));
  }
}

TEST(CsvReader, BadNumberAndRaggedRowAreAllReported) {
  const std::string m = error_of(kData / "bad_number.csv");
  EXPECT_THAT(m, HasSubstr("bad_number.csv:4:6"));
  EXPECT_THAT(m, HasSubstr("column 'x', row 3: 'abc' is not a number"));
  EXPECT_THAT(m, HasSubstr("bad_number.csv:6:1"));
  EXPECT_THAT(m, HasSubstr("row 5 has 4 fields, the header has 3 columns"));
}

TEST(CsvReader, TooShortRecord) {
  const std::string m = error_of(kData / "too_short.csv");
  EXPECT_THAT(m, HasSubstr("too short: 3 rows"));
}

TEST(CsvReader, PhaseColumnGivesContiguousPhases) {
  const fs::path f = fs::path(EVTOL_BINARY_DIR) / "test_out" / "metrics" / "phases.csv";
  fs::create_directories(f.parent_path());
  {
    std::ofstream o(f);
    o << "t,phase,x\n";
    const char* ph[] = {"ascent", "ascent", "ascent", "forward_acceleration", "forward_acceleration",
                        "deceleration", "deceleration", "descent", "descent", "descent"};
    for (int i = 0; i < 10; ++i) o << i * 0.1 << "," << ph[i] << "," << i << "\n";
  }
  const auto ts = read_timeseries_csv(f);
  ASSERT_EQ(ts.phases.size(), 4u);
  EXPECT_EQ(ts.phases[1].name, "forward_acceleration");
  EXPECT_NEAR(ts.phases[1].t_start_s, 0.3, 1e-12);
  EXPECT_NEAR(ts.phases[1].t_end_s, 0.5, 1e-12);
  EXPECT_NEAR(ts.phases[3].t_end_s, 0.9, 1e-12);
  EXPECT_EQ(ts.find("phase"), nullptr);  // text column, not numeric
}

}  // namespace
