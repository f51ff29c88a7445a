// write_significant against printf's "%.<d>g" (the C library's correctly rounded conversion).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

#include "evtol/record/number_format.hpp"

using evtol::record::kMaxNumberChars;
using evtol::record::write_significant;

namespace {

std::string ours(double x, int digits) {
  char buf[kMaxNumberChars + 1];
  char* end = write_significant(buf, x, digits);
  EXPECT_LE(end - buf, static_cast<long>(kMaxNumberChars));
  return std::string(buf, end);
}

std::string printf_g(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

}  // namespace

TEST(NumberFormat, SpecialValuesAndShapes) {
  EXPECT_EQ(ours(0.0, 9), "0");
  EXPECT_EQ(ours(-0.0, 9), "0");
  EXPECT_EQ(ours(std::numeric_limits<double>::quiet_NaN(), 9), "nan");
  EXPECT_EQ(ours(std::numeric_limits<double>::infinity(), 9), "inf");
  EXPECT_EQ(ours(-std::numeric_limits<double>::infinity(), 9), "-inf");
  EXPECT_EQ(ours(1.0, 9), "1");
  EXPECT_EQ(ours(-2.5, 9), "-2.5");
  EXPECT_EQ(ours(100.0, 9), "100");
  EXPECT_EQ(ours(123456789.0, 9), "123456789");
  EXPECT_EQ(ours(1234567890.0, 9), "1.23456789e+09");
  EXPECT_EQ(ours(0.0001, 9), "0.0001");
  EXPECT_EQ(ours(0.00001, 9), "1e-05");
  EXPECT_EQ(ours(9.999999999, 9), "10");
  EXPECT_EQ(ours(0.1 + 0.2, 9), "0.3");
  EXPECT_EQ(ours(1e-300, 9), "1e-300");
  EXPECT_EQ(ours(-3.0e12, 9), "-3e+12");
  EXPECT_EQ(ours(26.566, 17), "26.566");  // 17: shortest exact round trip
  EXPECT_EQ(ours(0.1 + 0.2, 17), "0.30000000000000004");
}

// Random values over the whole normal range and every digit count: the text is printf's, or
// (near a decimal tie, where the one-multiplication scaling may round the other way) differs by
// one unit in the last digit; it always parses back within one unit in the last digit (1.5 units allowed for the rounding of the parse back).
TEST(NumberFormat, MatchesPrintfOnRandomValues) {
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> mant(1.0, 10.0);
  std::uniform_int_distribution<int> expo(-300, 300);
  long compared = 0, differing = 0;
  for (int digits = 3; digits <= 16; ++digits) {
    for (int i = 0; i < 20000; ++i) {
      const double x = (i % 2 ? -1.0 : 1.0) * mant(rng) * std::pow(10.0, i % 3 ? expo(rng) % 12 : expo(rng));
      const std::string a = ours(x, digits), b = printf_g(x, digits);
      ++compared;
      if (a == b) continue;
      ++differing;
      const double va = std::strtod(a.c_str(), nullptr), vb = std::strtod(b.c_str(), nullptr);
      const double unit = std::pow(10.0, std::floor(std::log10(std::fabs(vb))) - digits + 1);
      EXPECT_LE(std::fabs(va - vb), 1.5 * unit) << x << " digits " << digits << ": " << a << " vs " << b;
    }
  }
  // Ties are rare: fewer than one value in 10^4 may differ.
  EXPECT_LT(differing, compared / 10000 + 1) << differing << " of " << compared << " differ";
}

TEST(NumberFormat, RoundTripsAtSeventeenDigits) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> d(-1e6, 1e6);
  for (int i = 0; i < 10000; ++i) {
    const double x = d(rng);
    EXPECT_EQ(std::strtod(ours(x, 17).c_str(), nullptr), x);
  }
}
