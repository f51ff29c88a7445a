#include "evtol/record/number_format.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>

#include "significant.hpp"

namespace evtol::record {
namespace detail {

Pow10Tables::Pow10Tables() {
  for (int k = kMinPow10; k <= kMaxPow10; ++k) {
    const std::string s = "1e" + std::to_string(k);
    pow10[static_cast<std::size_t>(k - kMinPow10)] = std::strtod(s.c_str(), nullptr);
  }
  for (int be = 0; be < 2048; ++be) {
    // floor(b log10 2) = 315653 b >> 20 for |b| < 2620 (Dragonbox's constant).
    const int e0 = ((be - 1023) * 315653) >> 20;
    const int next = e0 + 1 < kMinPow10 ? kMinPow10 : e0 + 1 > kMaxPow10 ? kMaxPow10 : e0 + 1;
    by_binary_exponent[static_cast<std::size_t>(be)] = {(*this)[next], e0};
  }
}

const Pow10Tables kPow10Tables;

}  // namespace detail

namespace {

char* general(char* out, double x, int digits) {
  char* const end = out + kMaxNumberChars;
  if (digits >= 17) return std::to_chars(out, end, x).ptr;
  return std::to_chars(out, end, x, std::chars_format::general, digits).ptr;
}

/// The shortest round trip of x (to_chars' text) when x is a multiple of 1e-6 with
/// 1e-3 <= |x| < 1e5 (simulation times): there the fixed notation is never longer than the
/// scientific one, m / 10^6 with m = round(|x| 10^6) reads back as x iff the correctly rounded
/// quotient (IEEE division) equals |x|, and then no shorter decimal does (the 10^-6 grid is
/// coarser than x's ulp, so no other point of it reads back as x). nullptr otherwise.
char* try_exact_micro(char* out, double x) {
  const double a = std::fabs(x);
  if (!(a >= 1e-3 && a < 1e5)) return nullptr;
  const auto m = static_cast<std::int64_t>(a * 1e6 + 0.5);
  if (static_cast<double>(m) / 1e6 != a) return nullptr;
  const auto ip = static_cast<std::uint32_t>(m / 1000000), fp = static_cast<std::uint32_t>(m % 1000000);
  const detail::Digits16 d = detail::digits16(ip * 1000u, fp * 100u);  // 5 + 8 digits
  char* p = out;
  *p = '-';
  p += x < 0.0;
  // Integer part: digits 0..4 of d.w1 after its leading zeros (at least one digit).
  const int ni = ip >= 10000 ? 5 : ip >= 1000 ? 4 : ip >= 100 ? 3 : ip >= 10 ? 2 : 1;
  detail::store64(p, d.w1 >> (8 * (5 - ni)));
  p += ni;
  if (fp == 0) return p;
  *p++ = '.';
  detail::store64(p, d.w2);  // the six fraction digits, then two zeros
  return p + (d.n - 8);
}

template <int D>
char* significant(char* out, double x) {
  if (char* p = detail::write_significant_fast<D>(out, x)) return p;
  return general(out, x, D);
}

using Writer = char* (*)(char*, double);
template <int... D>
constexpr std::array<Writer, sizeof...(D)> writers(std::integer_sequence<int, D...>) {
  return {&significant<D + 1>...};
}
constexpr auto kWriters = writers(std::make_integer_sequence<int, detail::kMaxFastDigits>{});

}  // namespace

char* write_significant(char* out, double x, int digits) {
  if (digits < 1) digits = 1;
  if (digits <= detail::kMaxFastDigits) return kWriters[static_cast<std::size_t>(digits - 1)](out, x);
  if (digits >= 17) {
    if (x == 0.0) {
      *out = '0';
      return out + 1;
    }
    if (char* p = try_exact_micro(out, x)) return p;
  }
  return general(out, x, digits);
}

}  // namespace evtol::record
