#include "evtol/record/number_format.hpp"

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

namespace evtol::record {
namespace {

constexpr int kMinPow = -330, kMaxPow = 330;
/// Up to 12 digits the one or two roundings of the scaling (<= ~2e-16 relative) stay ~1e-4 of a
/// unit in the last digit, so the result is printf's but for ties that close; beyond, to_chars.
constexpr int kMaxFastDigits = 12;

/// 10^k for k in [kMinPow, kMaxPow], correctly rounded (strtod); exact for 0 <= k <= 22.
const std::array<double, kMaxPow - kMinPow + 1>& pow10_table() {
  static const auto table = [] {
    std::array<double, kMaxPow - kMinPow + 1> t{};
    for (int k = kMinPow; k <= kMaxPow; ++k) {
      const std::string s = "1e" + std::to_string(k);
      t[static_cast<std::size_t>(k - kMinPow)] = std::strtod(s.c_str(), nullptr);
    }
    return t;
  }();
  return table;
}

constexpr std::uint64_t kPow10Int[] = {1ull,           10ull,           100ull,
                                       1000ull,        10000ull,        100000ull,
                                       1000000ull,     10000000ull,     100000000ull,
                                       1000000000ull,  10000000000ull,  100000000000ull,
                                       1000000000000ull, 10000000000000ull, 100000000000000ull,
                                       1000000000000000ull, 10000000000000000ull};

constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

/// Writes the 8 decimal digits of v < 10^8 (leading zeros included) at out[0..8), in 32-bit
/// arithmetic, two digits per table lookup.
inline void write8(char* out, std::uint32_t v) {
  const std::uint32_t hi = v / 10000, lo = v % 10000;
  std::memcpy(out + 0, kDigitPairs + 2 * (hi / 100), 2);
  std::memcpy(out + 2, kDigitPairs + 2 * (hi % 100), 2);
  std::memcpy(out + 4, kDigitPairs + 2 * (lo / 100), 2);
  std::memcpy(out + 6, kDigitPairs + 2 * (lo % 100), 2);
}

char* fallback(char* out, double x, int digits) {
  char* const end = out + kMaxNumberChars;
  if (digits >= 17) return std::to_chars(out, end, x).ptr;
  return std::to_chars(out, end, x, std::chars_format::general, digits).ptr;
}

}  // namespace

char* write_significant(char* out, double x, int digits) {
  if (digits < 1) digits = 1;
  if (x == 0.0) {
    *out = '0';
    return out + 1;
  }
  if (digits > kMaxFastDigits || !std::isfinite(x)) return fallback(out, x, digits);
  const double a = std::fabs(x);
  const auto bits = std::bit_cast<std::uint64_t>(a);
  const int b = static_cast<int>(bits >> 52) - 1023;  // a in [2^b, 2^(b+1)) (normal numbers)
  // Fast path for 2^-900 < a < 2^1000 (about 1e-271 .. 1e301), where every 10^k needed is a
  // normal double; beyond, the rare tiny or huge value goes to std::to_chars.
  if (b < -900 || b > 1000) return fallback(out, x, digits);

  // Decimal exponent e = floor(log10 a): floor(b log10 2) is e or e - 1, and the estimate
  // 78913 / 2^18 ~ log10 2 may be one lower still; the loop below corrects it by rescaling.
  int e = (b * 78913) >> 18;
  const auto& p10 = pow10_table();
  const std::uint64_t lo = kPow10Int[digits - 1], hi = kPow10Int[digits];
  std::uint64_t m = 0;
  for (;;) {
    // m = round(a 10^(digits-1-e)); scaled < 10^16 so the +0.5 and the cast round half up.
    const double scaled = a * p10[static_cast<std::size_t>(digits - 1 - e - kMinPow)];
    m = static_cast<std::uint64_t>(scaled + 0.5);
    if (m < hi) break;
    ++e;
  }
  if (m < lo) m = lo;  // only a hair below 10^e after rounding; cannot happen for normal input

  // The digits, left-aligned in a zero-padded field (the fixed-size copies below read up to 24).
  char field[24];
  std::memcpy(field + 8, "0000000000000000", 16);
  if (digits <= 8) {
    write8(field, static_cast<std::uint32_t>(m * kPow10Int[8 - digits]));
  } else {  // the leading digits - 8 (1..4) digits, then eight
    const auto top = static_cast<std::uint32_t>(m / 100000000u);
    char top4[8] = {};  // four digits, then padding that the 4-byte copy below may read
    std::memcpy(top4, kDigitPairs + 2 * (top / 100), 2);
    std::memcpy(top4 + 2, kDigitPairs + 2 * (top % 100), 2);
    const int nt = digits - 8;
    std::memcpy(field, top4 + 4 - nt, 4);  // only the first nt bytes matter: write8 follows
    write8(field + nt, static_cast<std::uint32_t>(m % 100000000u));
  }
  const char* const digit_buf = field;
  int n = digits;  // significant digits kept: strip trailing zeros
  while (n > 1 && digit_buf[n - 1] == '0') --n;

  char* p = out;
  if (x < 0.0) *p++ = '-';
  if (e >= -4 && e < digits) {  // fixed notation, as printf's %g (C11 7.21.6.1)
    if (e >= 0) {
      const int int_digits = e + 1;
      // Copies are of the whole 16-byte field (fixed size, no library call); the bytes past the
      // returned end are scratch inside the caller's kMaxNumberChars.
      if (n <= int_digits) {
        std::memcpy(p, digit_buf, 16);  // int_digits <= digits: zeros already follow in the field
        return p + int_digits;
      }
      std::memcpy(p, digit_buf, 16);
      p += int_digits;
      *p++ = '.';
      std::memcpy(p, digit_buf + int_digits, 8);
      if (n - int_digits > 8) std::memcpy(p + 8, digit_buf + int_digits + 8, 8);
      return p + (n - int_digits);
    }
    *p++ = '0';
    *p++ = '.';
    std::memcpy(p, "0000", 4);  // -e - 1 <= 3 leading zeros
    p += -e - 1;
    std::memcpy(p, digit_buf, 16);
    return p + n;
  }
  // Scientific: d[.ddd]e±XX (at least two exponent digits, as printf).
  *p++ = digit_buf[0];
  if (n > 1) {
    *p++ = '.';
    std::memcpy(p, digit_buf + 1, 15);
    p += n - 1;
  }
  *p++ = 'e';
  *p++ = e < 0 ? '-' : '+';
  const int ae = e < 0 ? -e : e;
  if (ae >= 100) *p++ = static_cast<char>('0' + ae / 100);
  std::memcpy(p, kDigitPairs + 2 * (ae % 100), 2);
  return p + 2;
}

}  // namespace evtol::record
