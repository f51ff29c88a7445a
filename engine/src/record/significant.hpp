#pragma once
// The fast path of record::write_significant(), a template on the digit count so that the time
// series writer can inline it into its row loop (engine/src/record/timeseries.cpp) with every
// constant folded. Private to engine/src/record; tests/unit/record checks it against printf.
//
// Per number: the decimal exponent from a table on the binary exponent and one comparison, one
// multiplication by the correctly rounded 10^k and a round-half-up to the integer m of D digits,
// then the digits of m in SIMD lanes (SSE2, baseline x86-64; a SWAR scalar twin elsewhere), and
// the printf %g layout with whole-word stores (no load of what was just stored, which would stall
// store forwarding). About 60 instructions for 9 digits, against ~150 for a digit-pair table
// and ~600 for std::to_chars.
#include <array>
#include <bit>
#include <cstdint>
#include <cstddef>
#include <cstring>

#include "evtol/record/number_format.hpp"

#if defined(__SSE2__) && defined(__x86_64__)
#define EVTOL_RECORD_SSE2 1
#include <emmintrin.h>
#endif

namespace evtol::record::detail {

inline constexpr int kMinPow10 = -330, kMaxPow10 = 330;
/// Up to 12 digits the one rounding of the scaling (<= ~1.1e-16 relative) stays ~1e-4 of a unit
/// in the last digit, so the result is printf's but for ties that close; beyond, to_chars.
inline constexpr int kMaxFastDigits = 12;

/// 10^k for k in [kMinPow10, kMaxPow10], correctly rounded (strtod; exact for 0 <= k <= 22), and
/// per biased binary exponent be the decimal exponent e0 = floor((be - 1023) log10 2) with the
/// rounded 10^(e0+1): |x| in [2^(be-1023), 2^(be-1022)) has floor(log10 |x|) = e0 + (|x| >=
/// 10^(e0+1)). Built once when the engine library loads (number_format.cpp).
struct Pow10Tables {
  std::array<double, kMaxPow10 - kMinPow10 + 1> pow10{};
  struct ExpRow {
    double next_pow10;
    int e0;
  };
  std::array<ExpRow, 2048> by_binary_exponent{};
  Pow10Tables();
  [[nodiscard]] double operator[](int k) const {
    return pow10[static_cast<std::size_t>(k - kMinPow10)];
  }
};
// Hidden: read directly, not through the GOT, by the engine's own code.
#if defined(__GNUC__)
#define EVTOL_RECORD_HIDDEN __attribute__((visibility("hidden")))
#else
#define EVTOL_RECORD_HIDDEN
#endif
EVTOL_RECORD_HIDDEN extern const Pow10Tables kPow10Tables;

inline constexpr std::uint64_t kPow10U64[] = {1ull,
                                              10ull,
                                              100ull,
                                              1000ull,
                                              10000ull,
                                              100000ull,
                                              1000000ull,
                                              10000000ull,
                                              100000000ull,
                                              1000000000ull,
                                              10000000000ull,
                                              100000000000ull,
                                              1000000000000ull,
                                              10000000000000ull,
                                              100000000000000ull,
                                              1000000000000000ull,
                                              10000000000000000ull};

inline constexpr std::uint64_t kAsciiZeros = 0x3030303030303030ull;

inline void store64(char* p, std::uint64_t w) { std::memcpy(p, &w, 8); }

/// Decimal digits of the 16-digit (zero-padded) number hi 10^8 + lo, hi, lo < 10^8, as two words
/// of ASCII digits (the most significant digit in the lowest byte, so a little-endian store
/// writes them in reading order), and the count of digits up to the last non-zero one.
struct Digits16 {
  std::uint64_t w1, w2;  ///< digits 0..7 and 8..15
  int n;                 ///< significant digits without trailing zeros (>= 1 when hi > 0)
#if defined(EVTOL_RECORD_SSE2)
  __m128i v;  ///< the same 16 bytes, kept in the vector register (stored without a round trip)
  void store(char* p) const { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); }
#else
  void store(char* p) const {
    store64(p, w1);
    store64(p + 8, w2);
  }
#endif
};

/// Scalar twin: the 8 digits of v < 10^8 split branch-free in SWAR lanes, 4+4 digits, 2+2 in
/// each half, 1+1 in each quarter (byte values 0..9).
inline std::uint64_t swar_digits8(std::uint32_t v) {
  std::uint64_t x = (v / 10000u) | (static_cast<std::uint64_t>(v % 10000u) << 32);
  const std::uint64_t q2 = ((x * 10486u) >> 20) & 0x0000007F0000007Full;  // lane / 100, < 10^4
  x = q2 | ((x - q2 * 100u) << 16);
  const std::uint64_t q1 = ((x * 103u) >> 10) & 0x000F000F000F000Full;  // lane / 10, < 100
  return q1 | ((x - q1 * 10u) << 8);
}

inline int swar_trailing_zero_digits(std::uint64_t w) { return w ? std::countl_zero(w) >> 3 : 8; }

inline Digits16 digits16_swar(std::uint32_t hi, std::uint32_t lo) {
  const std::uint64_t a = swar_digits8(hi), b = swar_digits8(lo);
  const int n = b ? 16 - swar_trailing_zero_digits(b) : 8 - swar_trailing_zero_digits(a);
  Digits16 d{};
  d.w1 = a | kAsciiZeros;
  d.w2 = b | kAsciiZeros;
  d.n = n;
#if defined(EVTOL_RECORD_SSE2)
  d.v = _mm_set_epi64x(static_cast<long long>(d.w2), static_cast<long long>(d.w1));
#endif
  return d;
}

#if defined(EVTOL_RECORD_SSE2)
/// The 8 digits of v < 10^8 in the eight 16-bit lanes: v = abcd efgh (scalar divmod 10^4), each
/// half broadcast to four lanes, floor(y / 10^k) for k = 3, 2, 1, 0 by two unsigned high
/// multiplications (4y c_k >> 16, then >> s_k through a multiplication by 2^(16 - s_k); exact for
/// y < 10^4, checked exhaustively in tests/unit/record), and the digit of each lane as the lane
/// minus ten times its left neighbour.
inline __m128i sse2_digits8(std::uint32_t v) {
  const std::uint32_t abcd = v / 10000u, efgh = v % 10000u;
  __m128i x = _mm_cvtsi32_si128(static_cast<int>((abcd | (efgh << 16)) << 2));  // lanes 4y
  x = _mm_unpacklo_epi16(x, x);
  x = _mm_unpacklo_epi32(x, x);  // [4abcd x4, 4efgh x4]
  const __m128i div = _mm_setr_epi16(8389, 5243, 13108, -32768, 8389, 5243, 13108, -32768);
  const __m128i shift = _mm_setr_epi16(128, 2048, 8192, -32768, 128, 2048, 8192, -32768);
  const __m128i q = _mm_mulhi_epu16(_mm_mulhi_epu16(x, div), shift);  // a ab abc abcd e ef ...
  const __m128i tens = _mm_slli_epi64(_mm_mullo_epi16(q, _mm_set1_epi16(10)), 16);
  return _mm_sub_epi16(q, tens);
}

/// A Digits16 from 16 digit bytes (values 0..9): ASCII, its two words and the significant count.
inline Digits16 digits_of_bytes(__m128i d) {
  const unsigned nonzero =
      ~static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(d, _mm_setzero_si128()))) & 0xFFFFu;
  const __m128i ascii = _mm_add_epi8(d, _mm_set1_epi8('0'));
  const auto w1 = static_cast<std::uint64_t>(_mm_cvtsi128_si64(ascii));
  const auto w2 = static_cast<std::uint64_t>(_mm_cvtsi128_si64(_mm_unpackhi_epi64(ascii, ascii)));
  return {w1, w2, nonzero ? 32 - std::countl_zero(nonzero) : 0, ascii};
}

inline Digits16 digits16_sse2(std::uint32_t hi, std::uint32_t lo) {
  return digits_of_bytes(_mm_packus_epi16(sse2_digits8(hi), sse2_digits8(lo)));
}
#endif

inline Digits16 digits16(std::uint32_t hi, std::uint32_t lo) {
#if defined(EVTOL_RECORD_SSE2)
  return digits16_sse2(hi, lo);
#else
  return digits16_swar(hi, lo);
#endif
}

/// The 9 digits of first 10^8 + rest (first < 10, rest < 10^8) left-aligned in a Digits16:
/// one 8-digit conversion, shifted one byte right behind the first digit.
inline Digits16 digits9(std::uint32_t first, std::uint32_t rest) {
#if defined(EVTOL_RECORD_SSE2)
  const __m128i d = _mm_packus_epi16(sse2_digits8(rest), _mm_setzero_si128());
  return digits_of_bytes(
      _mm_or_si128(_mm_slli_si128(d, 1), _mm_cvtsi32_si128(static_cast<int>(first))));
#else
  return digits16_swar(first * 10000000u + rest / 10u, (rest % 10u) * 10000000u);
#endif
}

/// |x| rounded to D significant digits: m in [10^(D-1), 10^D) and the decimal exponent e of the
/// rounded value, x ~ m 10^(e - D + 1). Requires x finite, non-zero, 2^-900 < |x| < 2^1001.
template <int D>
inline void scale(double a, unsigned biased_exp, std::uint64_t& m, int& e) {
  const auto& row = kPow10Tables.by_binary_exponent[biased_exp];
  e = row.e0 + (a >= row.next_pow10);
  // One multiplication by the correctly rounded power, rounded half up (scaled < 10^13, so
  // +0.5 is exact).
  m = static_cast<std::uint64_t>(static_cast<std::int64_t>(a * kPow10Tables[D - 1 - e] + 0.5));
  if (m >= kPow10U64[D]) [[unlikely]] {  // rounded up to the next power of ten
    ++e;
    m = static_cast<std::uint64_t>(static_cast<std::int64_t>(a * kPow10Tables[D - 1 - e] + 0.5));
  }
  // m >= 10^(D-1) holds: e is too high only when a lies within an ulp below a power of ten,
  // and then m rounds to exactly 10^(D-1).
}

/// The printf "%.Dg" layout (C11 7.21.6.1) of the rounded digits d with decimal exponent e:
/// sign, then fixed notation for -4 <= e < D, scientific (d[.ddd]e±XX, at least two exponent
/// digits) otherwise. Writes up to 48 bytes at out (scratch past the returned end).
template <int D>
inline char* layout(char* out, bool neg, int e, const Digits16& d) {
  char* p = out;
  *p = '-';
  p += neg;
  if (e >= 0 && e < D) {
    const int k = e + 1;  // integer digits
    d.store(p);
    p[k] = '.';
    // The fraction d[k..] one byte to the right, from the words shifted in registers.
    if (k < 8) {
      store64(p + k + 1, (d.w1 >> (8 * k)) | (d.w2 << (64 - 8 * k)));
      store64(p + k + 9, d.w2 >> (8 * k));
    } else {
      store64(p + k + 1, d.w2 >> (8 * (k - 8)));
    }
    return p + (d.n > k ? d.n + 1 : k);
  }
  if (e < 0 && e >= -4) {
    store64(p, 0x3030303030302E30ull);  // "0.000000": "0." and -e - 1 <= 3 leading zeros
    d.store(p + 1 - e);
    return p + 1 - e + d.n;
  }
  // Scientific: d[.ddd]e±XX (at least two exponent digits, as printf).
  d.store(p + 1);
  p[0] = static_cast<char>(d.w1);
  p[1] = '.';
  p += d.n > 1 ? d.n + 1 : 1;
  p[0] = 'e';
  p[1] = e < 0 ? '-' : '+';
  auto ae = static_cast<unsigned>(e < 0 ? -e : e);
  if (ae >= 100) {
    p[2] = static_cast<char>('0' + ae / 100);
    ae %= 100;
    ++p;
  }
  p[2] = static_cast<char>('0' + ae / 10);
  p[3] = static_cast<char>('0' + ae % 10);
  return p + 4;
}

/// The printf "%.Dg" text of x for 1 <= D <= kMaxFastDigits; nullptr where the caller must
/// take the general path (|x| outside ~1e-271 .. 1e301, nan, inf). Writes up to 48 bytes at
/// out (scratch past the returned end).
template <int D>
inline char* write_significant_fast(char* out, double x) {
  static_assert(D >= 1 && D <= kMaxFastDigits);
  const auto bits = std::bit_cast<std::uint64_t>(x);
  if ((bits << 1) == 0) {  // +-0
    *out = '0';
    return out + 1;
  }
  const auto biased = static_cast<unsigned>(bits >> 52) & 0x7FFu;
  if (biased - 124u > 1900u) [[unlikely]] return nullptr;  // b = biased - 1023 outside [-899, 1001]
  const double a = std::bit_cast<double>(bits & 0x7FFFFFFFFFFFFFFFull);
  std::uint64_t m = 0;
  int e = 0;
  scale<D>(a, biased, m, e);

  Digits16 d{};
  if constexpr (D == 9) {
    const auto first = static_cast<std::uint32_t>(m / 100000000u);
    d = digits9(first, static_cast<std::uint32_t>(m - first * std::uint64_t{100000000u}));
  } else if constexpr (D <= 8) {
    d = digits16(static_cast<std::uint32_t>(m * kPow10U64[8 - D]), 0u);
  } else {
    const std::uint64_t top = m / kPow10U64[D - 8];
    d = digits16(static_cast<std::uint32_t>(top),
                 static_cast<std::uint32_t>((m - top * kPow10U64[D - 8]) * kPow10U64[16 - D]));
  }

  return layout<D>(out, (bits >> 63) != 0, e, d);
}

}  // namespace evtol::record::detail

namespace evtol::record::detail {

/// ",v0,v1,..." at p with D significant digits, one number at a time (the portable path).
/// One number with D significant digits: the fast path, else the general one.
template <int D>
inline char* write_one(char* p, double x) {
  char* q = write_significant_fast<D>(p, x);
  return q != nullptr ? q : write_significant(p, x, D);
}

template <int D>
inline char* fields_scalar(char* p, const double* v, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    *p++ = ',';
    p = write_one<D>(p, v[i]);
  }
  return p;
}

using FieldsWriter = char* (*)(char*, const double*, std::size_t);

/// fields_scalar<digits> for 3 <= digits <= kMaxFastDigits, else nullptr (timeseries.cpp).
FieldsWriter scalar_fields_writer(int digits);

/// The same text as fields_scalar<digits>, four numbers at a time in AVX2 lanes (exponent,
/// scaling, rounding and digits; the layout per number), for 3 <= digits <= 9 on CPUs with AVX2
/// (checked once at run time, fields_avx2.cpp); nullptr otherwise.
FieldsWriter avx2_fields_writer(int digits);
/// The same with eight numbers a batch on CPUs with AVX-512 F/BW/DQ/VL/CD/VBMI/VBMI2 (Ice Lake,
/// Zen 4 and later); nullptr otherwise.
FieldsWriter avx512_fields_writer(int digits);

}  // namespace evtol::record::detail
