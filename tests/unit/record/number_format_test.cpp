// write_significant against printf's "%.<d>g" (the C library's correctly rounded conversion).
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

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

// --- The fast path's pieces (engine/src/record/significant.hpp, private to the engine) ---------
#include "../../../engine/src/record/significant.hpp"

namespace {

std::string digits_of(const evtol::record::detail::Digits16& d) {
  char b[16];
  std::memcpy(b, &d.w1, 8);
  std::memcpy(b + 8, &d.w2, 8);
  return std::string(b, 16);
}

std::string padded16(std::uint64_t hi, std::uint64_t lo) {
  char b[40];
  std::snprintf(b, sizeof b, "%08llu%08llu", static_cast<unsigned long long>(hi),
                static_cast<unsigned long long>(lo));
  return b;
}

int significant_count(const std::string& s) {
  int n = static_cast<int>(s.size());
  while (n > 0 && s[static_cast<std::size_t>(n - 1)] == '0') --n;
  return n;
}

}  // namespace

// The SIMD and SWAR digit conversions give the zero-padded decimal digits and the count without
// trailing zeros. Every 4-digit lane value (where the multiplier constants must be exact) in both
// halves, then random 16-digit pairs.
TEST(NumberFormatDigits, EightDigitLanesAreExactForEveryFourDigitValue) {
  using namespace evtol::record::detail;
  for (std::uint32_t y = 0; y < 10000; ++y) {
    for (const std::uint32_t v : {y, y * 10000u, y * 10001u}) {
      const std::string want = padded16(v, 0);
      const Digits16 swar = digits16_swar(v, 0);
      ASSERT_EQ(digits_of(swar), want) << v;
      ASSERT_EQ(swar.n, significant_count(want)) << v;
#if defined(EVTOL_RECORD_SSE2)
      const Digits16 simd = digits16_sse2(v, 0);
      ASSERT_EQ(digits_of(simd), want) << v;
      ASSERT_EQ(simd.n, swar.n) << v;
#endif
    }
  }
}

TEST(NumberFormatDigits, SixteenAndNineDigitConversionsAgree) {
  using namespace evtol::record::detail;
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<std::uint32_t> eight(0, 99999999), one(0, 9);
  for (int i = 0; i < 200000; ++i) {
    const std::uint32_t hi = eight(rng), lo = i % 4 == 0 ? (eight(rng) / 1000) * 1000 : eight(rng);
    const std::string want = padded16(hi, lo);
    const Digits16 d = digits16(hi, lo);
    ASSERT_EQ(digits_of(d), want);
    ASSERT_EQ(d.n, significant_count(want));
    const std::uint32_t first = one(rng), rest = i % 3 == 0 ? (eight(rng) / 100) * 100 : eight(rng);
    const Digits16 d9 = digits9(first, rest);
    const std::string want9 = padded16(first * 10000000ull + rest / 10, (rest % 10) * 10000000ull);
    ASSERT_EQ(digits_of(d9), want9) << first << " " << rest;
    ASSERT_EQ(d9.n, significant_count(want9)) << first << " " << rest;
  }
}

// 17 digits (the `t` column): simulation times take a path without std::to_chars; the text must be
// to_chars' shortest round trip, for multiples of every usual step and for arbitrary values.
TEST(NumberFormat, ExactTimesAreToCharsShortest) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<long> steps(0, 50000000);
  std::uniform_real_distribution<double> any(-2e5, 2e5);
  for (const double dt : {1e-3, 2e-3, 5e-4, 1e-4, 2.5e-4, 1e-2, 0.1, 1.0 / 3.0}) {
    for (int i = 0; i < 20000; ++i) {
      const double t = static_cast<double>(steps(rng) % (i % 2 ? 100000 : 50000000)) * dt;
      char want[64];
      char* end = std::to_chars(want, want + sizeof want, t).ptr;
      ASSERT_EQ(ours(t, 17), std::string(want, end)) << "t = " << t << " (dt " << dt << ")";
      end = std::to_chars(want, want + sizeof want, -t).ptr;
      ASSERT_EQ(ours(-t, 17), std::string(want, end)) << "t = " << -t;
    }
  }
  for (int i = 0; i < 20000; ++i) {
    const double x = any(rng);
    char want[64];
    char* end = std::to_chars(want, want + sizeof want, x).ptr;
    ASSERT_EQ(ours(x, 17), std::string(want, end));
  }
}

// The AVX2 row writer (where the CPU has AVX2) gives the scalar writer's text, byte for byte, on
// rows mixing every layout: zeros, signs, fixed and scientific, values that round up to the next
// power of ten, subnormal, huge and non-finite values, and lengths that are not multiples of four.
TEST(NumberFormatRows, Avx2WriterMatchesTheScalarOne) {
  using namespace evtol::record::detail;
  // Skipped only on CPUs without AVX2, where the writer is not used either.
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("bmi2")) {
    GTEST_SKIP() << "this CPU has no AVX2";
  }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> mant(1.0, 10.0);
  std::uniform_int_distribution<int> expo(-46, 30), kind(0, 15), len(1, 70);
  const double specials[] = {0.0, -0.0, 1e-310, -4.9e-324, 1e305, -1.7e308,
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN(), 9.9999999996, 0.00099999999996,
                             99999.99999, 1e-5, 1.0, 100.0, 123456789.0};
  std::vector<double> row;
  std::vector<char> a(70 * 64), b(70 * 64), c(70 * 64 + 64);
  long avx512_rows = 0;
  for (int digits = 3; digits <= 9; ++digits) {
    const FieldsWriter fast = avx2_fields_writer(digits);
    ASSERT_NE(fast, nullptr);
    ASSERT_NE(scalar_fields_writer(digits), nullptr);
    for (int r = 0; r < 4000; ++r) {
      row.resize(static_cast<std::size_t>(len(rng)));
      for (double& x : row) {
        const int k = kind(rng);
        x = k == 0 ? specials[static_cast<std::size_t>(expo(rng) + 46) % std::size(specials)]
                   : (k % 2 ? -1.0 : 1.0) * mant(rng) * std::pow(10.0, expo(rng));
      }
      char* ea = fast(a.data(), row.data(), row.size());
      char* eb = scalar_fields_writer(digits)(b.data(), row.data(), row.size());
      ASSERT_EQ(std::string(a.data(), ea), std::string(b.data(), eb)) << "digits " << digits;
      if (const FieldsWriter wide = avx512_fields_writer(digits)) {
        ++avx512_rows;
        char* ec = wide(c.data(), row.data(), row.size());
        ASSERT_EQ(std::string(c.data(), ec), std::string(b.data(), eb)) << "AVX-512, digits " << digits;
      }
    }
  }
  // Where the CPU has it, the AVX-512 writer was compared on every row.
  if (__builtin_cpu_supports("avx512vbmi2")) {
    EXPECT_EQ(avx512_rows, 7 * 4000);
  }
}
