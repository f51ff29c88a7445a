// AVX2 batch formatting of time-series rows (detail::avx2_fields_writer, significant.hpp): four
// numbers per batch through the exponent lookup, the scaling by the correctly rounded 10^k, the
// round-half-up and the digit split, with the same operations in the same order as the scalar
// path so the text is identical (tests/unit/record compares them); the printf layout stays per
// number (detail::layout). Compiled for AVX2 function by function (target attribute), chosen at
// run time, so the engine still runs on any x86-64.
#include "significant.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && defined(EVTOL_RECORD_SSE2)
#include <immintrin.h>

// GCC 12's AVX-512 intrinsics start from a self-initialised "undefined" vector and warn about it
// where they are inlined (GCC PR 105593, fixed in GCC 13).
#if !defined(__clang__) && __GNUC__ < 13
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#define EVTOL_AVX2 __attribute__((target("avx2,bmi,bmi2,lzcnt,popcnt")))

#include <array>
#include <bit>
#include <cstring>

namespace evtol::record::detail {
namespace {

EVTOL_AVX2 inline __m256i set64(std::int64_t x) { return _mm256_set1_epi64x(x); }

/// Field layouts as one byte shuffle of a number's 16-byte block [9 ASCII digits, '0' x4,
/// exponent sign, exponent tens, exponent ones] and an OR of constant bytes: the whole field
/// ",[-]text" is built in one register and stored at once (at most 16 bytes; the next field
/// overwrites what lies past its length). Generated once from the printf %g rules:
/// fixed for e in [0, 8] (integer digits k = e + 1, '.', the rest), fixed for e in [-4, -1]
/// ("0." and -e - 1 zeros, then the digits), scientific with n significant digits
/// (d[.d..]e±XX, two-digit exponents), and zero.
struct FieldLayout {
  __m128i shuffle;  ///< source byte per output byte, 0x80: none
  __m128i constant;  ///< bytes ORed in (',', '-', '.', '0', 'e')
};
constexpr int kLayoutFixed = 0;     // + 2 e + neg, e in [0, 8]
constexpr int kLayoutSmall = 18;    // + 2 (-e - 1) + neg, e in [-4, -1]
constexpr int kLayoutSci = 26;      // + 2 (n - 1) + neg, n in [1, 9]
constexpr int kLayoutZero = 44;
constexpr int kLayoutCount = 45;
constexpr int kSrcExpSign = 13, kSrcExpTens = 14, kSrcExpOnes = 15;

struct FieldLayouts {
  alignas(16) std::array<FieldLayout, kLayoutCount> at{};
  FieldLayouts() {
    for (int id = 0; id < kLayoutCount; ++id) {
      alignas(16) unsigned char shuf[16], cons[16];
      std::memset(shuf, 0x80, 16);
      std::memset(cons, 0, 16);
      int o = 0;
      auto constant = [&](char c) { cons[o++] = static_cast<unsigned char>(c); };
      auto source = [&](int src) { shuf[o++] = static_cast<unsigned char>(src); };
      constant(',');
      if (id == kLayoutZero) {
        constant('0');
      } else {
        if (id % 2) constant('-');
        if (id < kLayoutSmall) {  // fixed, e >= 0
          const int k = (id - kLayoutFixed) / 2 + 1;
          for (int i = 0; i < k; ++i) source(i);
          constant('.');
          for (int i = k; i < 9; ++i) source(i);
        } else if (id < kLayoutSci) {  // fixed, e < 0
          const int zeros = (id - kLayoutSmall) / 2;  // -e - 1
          constant('0');
          constant('.');
          for (int i = 0; i < zeros; ++i) constant('0');
          for (int i = 0; i < 9; ++i) source(i);
        } else {  // scientific
          const int n = (id - kLayoutSci) / 2 + 1;
          source(0);
          if (n > 1) {
            constant('.');
            for (int i = 1; i < n; ++i) source(i);
          }
          constant('e');
          source(kSrcExpSign);
          source(kSrcExpTens);
          source(kSrcExpOnes);
        }
      }
      std::memcpy(&at[static_cast<std::size_t>(id)].shuffle, shuf, 16);
      std::memcpy(&at[static_cast<std::size_t>(id)].constant, cons, 16);
    }
  }
};
const FieldLayouts kFieldLayouts;

/// Length and layout id of a field by exponent class (e + 4 for the fixed notation, 13 for the
/// scientific one, 14 for zero): len = 1 (',') + neg + (n > t ? n + b : c), id = id + neg + id_per_digit (n - 1).
struct LengthRule {
  int t, b, c, id, id_per_digit;
};
template <int D>
struct LengthRules {
  std::array<LengthRule, 15> at{};
  constexpr LengthRules() {
    at[14] = {99, 0, 1, kLayoutZero, 0};  // +-0: ",0"
    for (int cls = 0; cls < 14; ++cls) {
      const int e = cls - 4;
      if (cls < 13 && e < D && e >= 0) {
        at[static_cast<std::size_t>(cls)] = {e + 1, 1, e + 1, kLayoutFixed + 2 * e, 0};
      } else if (cls < 13 && e < 0) {
        at[static_cast<std::size_t>(cls)] = {0, 1 - e, 0, kLayoutSmall + 2 * (-e - 1), 0};
      } else {  // scientific: d[.ddd] and "e±XX"
        at[static_cast<std::size_t>(cls)] = {1, 5, 5, kLayoutSci, 2};
      }
    }
  }
};
template <int D>
constexpr LengthRules<D> kLengthRules{};

/// 10^k for the four int32 k - kMinPow10 in idx (the masked form: GCC 12's plain gather reads an
/// undefined source and warns, -Wmaybe-uninitialized).
EVTOL_AVX2 inline __m256d gather_pow10(__m128i idx) {
  // Four scalar loads: cheaper than vgatherdpd on the AMD cores this runs on (Zen 4).
  const double* t = kPow10Tables.pow10.data();
  const __m128d lo = _mm_loadh_pd(_mm_load_sd(t + _mm_cvtsi128_si32(idx)), t + _mm_extract_epi32(idx, 1));
  const __m128d hi = _mm_loadh_pd(_mm_load_sd(t + _mm_extract_epi32(idx, 2)), t + _mm_extract_epi32(idx, 3));
  return _mm256_insertf128_pd(_mm256_castpd128_pd256(lo), hi, 1);
}

/// floor(a 10^(D-1-e) + 0.5) as int64 lanes (exact: the result is below 2^52).
template <int D>
EVTOL_AVX2 inline __m256i rounded_mantissa(__m256d a, __m128i e) {
  const __m256d scale = gather_pow10(_mm_sub_epi32(_mm_set1_epi32(D - 1 - kMinPow10), e));
  const __m256d r = _mm256_floor_pd(_mm256_add_pd(_mm256_mul_pd(a, scale), _mm256_set1_pd(0.5)));
  const __m256d two52 = _mm256_set1_pd(0x1p52);
  return _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(r, two52)), _mm256_castpd_si256(two52));
}

/// The 8 digits (bytes 0..7, then 8 zero bytes) of the numbers in the low qword of each 128-bit
/// lane of w_two (4abcd | 4efgh << 16), one number per lane, as in sse2_digits8.
EVTOL_AVX2 inline __m256i digit_lanes(__m256i w_two) {
  const __m256i spread = _mm256_setr_epi8(0, 1, 0, 1, 0, 1, 0, 1, 2, 3, 2, 3, 2, 3, 2, 3,  //
                                          0, 1, 0, 1, 0, 1, 0, 1, 2, 3, 2, 3, 2, 3, 2, 3);
  const __m256i x = _mm256_shuffle_epi8(w_two, spread);
  const __m256i div = _mm256_setr_epi16(8389, 5243, 13108, -32768, 8389, 5243, 13108, -32768,  //
                                        8389, 5243, 13108, -32768, 8389, 5243, 13108, -32768);
  const __m256i shift = _mm256_setr_epi16(128, 2048, 8192, -32768, 128, 2048, 8192, -32768,  //
                                          128, 2048, 8192, -32768, 128, 2048, 8192, -32768);
  const __m256i q = _mm256_mulhi_epu16(_mm256_mulhi_epu16(x, div), shift);
  const __m256i tens = _mm256_slli_epi64(_mm256_mullo_epi16(q, _mm256_set1_epi16(10)), 16);
  return _mm256_packus_epi16(_mm256_sub_epi16(q, tens), _mm256_setzero_si256());
}


template <int D>
EVTOL_AVX2 char* fields_avx2(char* p, const double* v, std::size_t count) {
  static_assert(D >= 3 && D <= 9);
  alignas(32) unsigned char blocks[64];
  alignas(16) std::int32_t clsbuf[4], negbuf[4];
  const __m256i pick = _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6);  // low dwords of 4 lanes
  std::size_t i = 0;
  for (; i + 4 <= count; i += 4) {
    const __m256i bits = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(v + i));
    const __m256i biased = _mm256_and_si256(_mm256_srli_epi64(bits, 52), set64(0x7FF));
    // The fast range of write_significant_fast (124 <= biased <= 2024); zeros, tiny, huge, nan
    // and inf lanes take the scalar path, their arithmetic here runs on 1.0.
    const __m256i good = _mm256_and_si256(_mm256_cmpgt_epi64(biased, set64(123)),
                                          _mm256_cmpgt_epi64(set64(2025), biased));
    const __m256d a = _mm256_blendv_pd(
        _mm256_set1_pd(1.0), _mm256_castsi256_pd(_mm256_and_si256(bits, set64(0x7FFFFFFFFFFFFFFF))),
        _mm256_castsi256_pd(good));
    const __m256i be = _mm256_blendv_epi8(set64(1023), biased, good);
    // e0 = floor(b log10 2) = 315653 b >> 20 (|315653 b| < 2^31: the low dword holds it).
    const __m256i prod = _mm256_mul_epi32(_mm256_sub_epi64(be, set64(1023)), set64(315653));
    const __m128i e0 =
        _mm_srai_epi32(_mm256_castsi256_si128(_mm256_permutevar8x32_epi32(prod, pick)), 20);
    const __m256d next = gather_pow10(_mm_add_epi32(e0, _mm_set1_epi32(1 - kMinPow10)));
    const __m256i ge = _mm256_castpd_si256(_mm256_cmp_pd(a, next, _CMP_GE_OQ));
    __m128i e = _mm_sub_epi32(e0, _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(ge, pick)));
    __m256i m = rounded_mantissa<D>(a, e);
    const __m256i over = _mm256_cmpgt_epi64(m, set64(static_cast<std::int64_t>(kPow10U64[D]) - 1));
    if (!_mm256_testz_si256(over, over)) [[unlikely]] {  // rounded up to the next power of ten
      e = _mm_sub_epi32(e, _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(over, pick)));
      m = rounded_mantissa<D>(a, e);
    }
    // Layout class per number (int32 lanes): e + 4 for the fixed notation (-4 <= e < D), 13 for
    // the scientific one, 14 for zero; the sign (0 for zero); and whether any number needs the
    // scalar path (outside the fast range, or a three-digit exponent).
    const __m128i zero32 = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(
        _mm256_cmpeq_epi64(_mm256_slli_epi64(bits, 1), _mm256_setzero_si256()), pick));
    const __m128i good32 = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(good, pick));
    const __m128i e4 = _mm_add_epi32(e, _mm_set1_epi32(4));
    const __m128i fixed = _mm_and_si128(_mm_cmpgt_epi32(e4, _mm_set1_epi32(-1)),
                                        _mm_cmpgt_epi32(_mm_set1_epi32(D + 4), e4));
    const __m128i cls = _mm_blendv_epi8(_mm_blendv_epi8(_mm_set1_epi32(13), e4, fixed),
                                        _mm_set1_epi32(14), zero32);
    const __m128i big_exp = _mm_cmpgt_epi32(_mm_abs_epi32(e), _mm_set1_epi32(99));
    const __m128i special = _mm_andnot_si128(
        zero32, _mm_or_si128(_mm_andnot_si128(good32, _mm_set1_epi32(-1)), big_exp));
    const __m128i neg32 = _mm_andnot_si128(
        zero32,
        _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_srli_epi64(bits, 63), pick)));
    if (_mm_movemask_epi8(special) != 0) [[unlikely]] {
      for (std::size_t j = 0; j < 4; ++j) {
        *p++ = ',';
        p = write_one<D>(p, v[i + j]);
      }
      continue;
    }
    // Digits: D = 9 splits off the first digit (m / 10^8 by 2^57 / 10^8 rounded up), D <= 8
    // left-aligns m in 8 digits; then 4 + 4 digits (rest / 10^4 by 2^45 / 10^4 rounded up).
    __m256i rest, first = _mm256_setzero_si256();
    if constexpr (D == 9) {
      first = _mm256_srli_epi64(_mm256_mul_epu32(m, set64(1441151881)), 57);
      rest = _mm256_sub_epi64(m, _mm256_mul_epu32(first, set64(100000000)));
    } else {
      rest = _mm256_mul_epu32(m, set64(static_cast<std::int64_t>(kPow10U64[8 - D])));
    }
    const __m256i abcd = _mm256_srli_epi64(_mm256_mul_epu32(rest, set64(3518437209)), 45);
    const __m256i efgh = _mm256_sub_epi64(rest, _mm256_mul_epu32(abcd, set64(10000)));
    const __m256i w = _mm256_slli_epi64(_mm256_or_si256(abcd, _mm256_slli_epi64(efgh, 16)), 2);
    __m256i b01 = digit_lanes(_mm256_permute4x64_epi64(w, 0x50));  // numbers 0, 1
    __m256i b23 = digit_lanes(_mm256_permute4x64_epi64(w, 0xFA));  // numbers 2, 3
    if constexpr (D == 9) {
      const __m256i lane_first = _mm256_setr_epi64x(0xFF, 0, 0xFF, 0);
      b01 = _mm256_or_si256(_mm256_slli_si256(b01, 1),
                            _mm256_and_si256(_mm256_permute4x64_epi64(first, 0x50), lane_first));
      b23 = _mm256_or_si256(_mm256_slli_si256(b23, 1),
                            _mm256_and_si256(_mm256_permute4x64_epi64(first, 0xFA), lane_first));
    }
    const auto zeros01 = static_cast<std::uint32_t>(
        _mm256_movemask_epi8(_mm256_cmpeq_epi8(b01, _mm256_setzero_si256())));
    const auto zeros23 = static_cast<std::uint32_t>(
        _mm256_movemask_epi8(_mm256_cmpeq_epi8(b23, _mm256_setzero_si256())));
    // Exponent characters at bytes 13..15 of each block: sign, tens, ones of |e| (< 100 here).
    const __m128i ae = _mm_abs_epi32(e);
    const __m128i tens = _mm_srli_epi32(_mm_mullo_epi32(ae, _mm_set1_epi32(205)), 11);  // ae / 10
    const __m128i ones = _mm_sub_epi32(ae, _mm_mullo_epi32(tens, _mm_set1_epi32(10)));
    const __m128i esign = _mm_blendv_epi8(_mm_set1_epi32('+'), _mm_set1_epi32('-'),
                                          _mm_cmpgt_epi32(_mm_setzero_si128(), e));
    const __m128i echars = _mm_or_si128(
        _mm_slli_epi32(esign, 8),
        _mm_or_si128(_mm_slli_epi32(_mm_add_epi32(tens, _mm_set1_epi32('0')), 16),
                     _mm_slli_epi32(_mm_add_epi32(ones, _mm_set1_epi32('0')), 24)));
    const __m256i ech = _mm256_castsi128_si256(echars);
    const __m256i ascii0 = _mm256_set1_epi8('0');
    const __m256i a01 = _mm256_blend_epi32(
        _mm256_add_epi8(b01, ascii0),
        _mm256_permutevar8x32_epi32(ech, _mm256_setr_epi32(0, 0, 0, 0, 1, 1, 1, 1)), 0x88);
    const __m256i a23 = _mm256_blend_epi32(
        _mm256_add_epi8(b23, ascii0),
        _mm256_permutevar8x32_epi32(ech, _mm256_setr_epi32(2, 2, 2, 2, 3, 3, 3, 3)), 0x88);
    _mm256_store_si256(reinterpret_cast<__m256i*>(blocks), a01);
    _mm256_store_si256(reinterpret_cast<__m256i*>(blocks + 32), a23);
    _mm_store_si128(reinterpret_cast<__m128i*>(clsbuf), cls);
    _mm_store_si128(reinterpret_cast<__m128i*>(negbuf), neg32);
    const std::uint64_t zeros = zeros01 | (static_cast<std::uint64_t>(zeros23) << 32);
    // Per number: the layout class from e (fixed for -4 <= e < D, else scientific), then
    // length = sign/comma + (n > T ? n + B : C) and the layout id, from a small table.
    for (int j = 0; j < 4; ++j) {
      const int neg = negbuf[j];
      const auto nonzero = static_cast<unsigned>(~(zeros >> (16 * j)) & 0xFFFFu);
      const int n = 32 - std::countl_zero(nonzero);  // digits up to the last non-zero one
      const LengthRule& r = kLengthRules<D>.at[static_cast<std::size_t>(clsbuf[j])];
      const int id = r.id + neg + r.id_per_digit * (n - 1);
      const int len = 1 + neg + (n > r.t ? n + r.b : r.c);
      const FieldLayout& f = kFieldLayouts.at[static_cast<std::size_t>(id)];
      const __m128i blk = _mm_load_si128(reinterpret_cast<const __m128i*>(blocks + 16 * j));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(p),
                       _mm_or_si128(_mm_shuffle_epi8(blk, f.shuffle), f.constant));
      p += len;
    }
  }
  for (; i < count; ++i) {
    *p++ = ',';
    p = write_one<D>(p, v[i]);
  }
  return p;
}

// ---------------------------------------------------------------- AVX-512 (8 numbers a batch)
// The same arithmetic as fields_avx2 on eight lanes, with three changes that remove its per
// number work: the powers of ten come from a 64-entry window of the table held in registers
// (two-source permutes, no gather; values outside about 1e-40 .. 1e23 send their batch to the
// scalar path), the lengths, layout ids and significant-digit counts are vector lanes too, and
// the eight fields, each built in a 128-bit lane by the layout shuffle, are packed together by
// one byte compression (VBMI2) and stored at once.

#define EVTOL_AVX512                                                                        \
  __attribute__((target("avx512f,avx512bw,avx512dq,avx512vl,avx512cd,avx512vbmi,avx512vbmi2," \
                        "bmi,bmi2,lzcnt,popcnt")))

EVTOL_AVX512 inline __m512i set64x8(std::int64_t x) { return _mm512_set1_epi64(x); }

/// LengthRules<D> rows packed one per qword (t | b << 8 | c << 16 | id << 24 | per_digit << 32)
/// for the 15 classes, as two 8-lane registers for a two-source permute.
template <int D>
struct PackedRules {
  __m512i lo, hi;
  PackedRules() {
    alignas(64) std::int64_t rows[16] = {};
    for (std::size_t c = 0; c < 15; ++c) {
      const LengthRule& r = kLengthRules<D>.at[c];
      rows[c] = static_cast<std::int64_t>(r.t) | (static_cast<std::int64_t>(r.b) << 8) |
                (static_cast<std::int64_t>(r.c) << 16) | (static_cast<std::int64_t>(r.id) << 24) |
                (static_cast<std::int64_t>(r.id_per_digit != 0) << 32);
    }
    std::memcpy(&lo, rows, 64);
    std::memcpy(&hi, rows + 8, 64);
  }
};
template <int D>
const PackedRules<D> kPackedRules{};

/// "?±TO" per decimal exponent e in [-40, 23] (byte 1 the sign, 2 and 3 the digits of |e|), as
/// the dwords of four 16-lane registers.
struct ExponentChars {
  __m512i q[4];
  ExponentChars() {
    alignas(64) std::uint32_t d[64];
    for (int i = 0; i < 64; ++i) {
      const int e = i - 40, ae = e < 0 ? -e : e;
      d[i] = (static_cast<std::uint32_t>(e < 0 ? '-' : '+') << 8) |
             (static_cast<std::uint32_t>('0' + ae / 10) << 16) |
             (static_cast<std::uint32_t>('0' + ae % 10) << 24);
    }
    std::memcpy(q, d, sizeof d);
  }
};
const ExponentChars kExponentChars;

/// w[j] for the 64-entry window held in t[0..8) (8 doubles each), j in [0, 64) per lane.
EVTOL_AVX512 inline __m512d window64(const __m512d* t, __m512i j) {
  const __m512d q0 = _mm512_permutex2var_pd(t[0], j, t[1]);
  const __m512d q1 = _mm512_permutex2var_pd(t[2], j, t[3]);
  const __m512d q2 = _mm512_permutex2var_pd(t[4], j, t[5]);
  const __m512d q3 = _mm512_permutex2var_pd(t[6], j, t[7]);
  const __mmask8 b4 = _mm512_test_epi64_mask(j, set64x8(16));
  const __mmask8 b5 = _mm512_test_epi64_mask(j, set64x8(32));
  return _mm512_mask_blend_pd(b5, _mm512_mask_blend_pd(b4, q0, q1), _mm512_mask_blend_pd(b4, q2, q3));
}

/// floor(a s + 0.5) as int64, with the product and the sum each rounded once (no fused
/// multiply-add, which would round differently from the scalar path).
EVTOL_AVX512 inline __m512i round_half_up(__m512d a, __m512d s) {
  constexpr int kNear = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
  const __m512d x = _mm512_add_round_pd(_mm512_mul_round_pd(a, s, kNear), _mm512_set1_pd(0.5), kNear);
  return _mm512_cvttpd_epi64(x);
}

/// Digit bytes of four numbers (one per 128-bit lane: the 8 digits of rest, bytes 0..7) from
/// w = 4abcd | 4efgh << 16 of lanes idx.
EVTOL_AVX512 inline __m512i digit_lanes4(__m512i w, __m512i idx) {
  const __m512i spread = _mm512_broadcast_i32x4(
      _mm_setr_epi8(0, 1, 0, 1, 0, 1, 0, 1, 2, 3, 2, 3, 2, 3, 2, 3));
  const __m512i x = _mm512_shuffle_epi8(_mm512_permutexvar_epi64(idx, w), spread);
  const __m512i div = _mm512_broadcast_i32x4(_mm_setr_epi16(8389, 5243, 13108, -32768, 8389, 5243, 13108, -32768));
  const __m512i shift = _mm512_broadcast_i32x4(_mm_setr_epi16(128, 2048, 8192, -32768, 128, 2048, 8192, -32768));
  const __m512i q = _mm512_mulhi_epu16(_mm512_mulhi_epu16(x, div), shift);
  const __m512i tens = _mm512_slli_epi64(_mm512_mullo_epi16(q, _mm512_set1_epi16(10)), 16);
  return _mm512_packus_epi16(_mm512_sub_epi16(q, tens), _mm512_setzero_si512());
}

/// The fields of four numbers (lanes of `blocks`, layout ids id[0..4), lengths in `len_bytes`
/// broadcast per lane), packed and stored at p; returns the end.
EVTOL_AVX512 inline char* emit4(char* p, __m512i blocks, const std::int64_t* id, __m512i len_bytes) {
  const auto* rows = reinterpret_cast<const char*>(kFieldLayouts.at.data());
  static_assert(sizeof(FieldLayout) == 32);
  const __m256i row0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rows + 32 * id[0]));
  const __m256i row1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rows + 32 * id[1]));
  const __m256i row2 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rows + 32 * id[2]));
  const __m256i row3 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rows + 32 * id[3]));
  const __m512i r01 = _mm512_inserti64x4(_mm512_castsi256_si512(row0), row1, 1);  // s0 c0 s1 c1
  const __m512i r23 = _mm512_inserti64x4(_mm512_castsi256_si512(row2), row3, 1);  // s2 c2 s3 c3
  const __m512i shuf = _mm512_permutex2var_epi64(r01, _mm512_setr_epi64(0, 1, 4, 5, 8, 9, 12, 13), r23);
  const __m512i cons = _mm512_permutex2var_epi64(r01, _mm512_setr_epi64(2, 3, 6, 7, 10, 11, 14, 15), r23);
  const __m512i fields = _mm512_or_si512(_mm512_shuffle_epi8(blocks, shuf), cons);
  const __m512i in_lane = _mm512_broadcast_i32x4(
      _mm_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
  const __mmask64 keep = _mm512_cmplt_epu8_mask(in_lane, len_bytes);
  _mm512_storeu_si512(p, _mm512_maskz_compress_epi8(keep, fields));
  return p + _mm_popcnt_u64(keep);
}

template <int D>
EVTOL_AVX512 char* fields_avx512(char* p, const double* v, std::size_t count) {
  static_assert(D >= 3 && D <= 9);
  // Window: w[j] = 10^(D - 24 + j), so 10^(D-1-e) at j = 23 - e, for e in [-40, 23].
  __m512d pow10w[8];
  for (int k = 0; k < 8; ++k) {
    pow10w[k] = _mm512_loadu_pd(kPow10Tables.pow10.data() + (D - 24 - kMinPow10) + 8 * k);
  }
  alignas(64) std::int64_t ids[8];
  std::size_t i = 0;
  while (i < count) {
    const std::size_t left = count - i;
    const __mmask8 lanes = left >= 8 ? __mmask8{0xFF} : static_cast<__mmask8>((1u << left) - 1u);
    const __m512i bits = _mm512_castpd_si512(_mm512_maskz_loadu_pd(lanes, v + i));
    const __m512i two_x = _mm512_slli_epi64(bits, 1);
    const __mmask8 zero = _mm512_testn_epi64_mask(two_x, two_x) & lanes;
    const __m512i biased = _mm512_srli_epi64(two_x, 53);
    const __m512i e0 =
        _mm512_srai_epi64(_mm512_mul_epi32(_mm512_sub_epi64(biased, set64x8(1023)), set64x8(315653)), 20);
    const __m512d a = _mm512_castsi512_pd(_mm512_srli_epi64(two_x, 1));
    // e = e0 or e0 + 1: scale by 10^(D-1-e0) and take e0 + 1 where that rounds to D + 1 digits.
    // Same result as the scalar path's comparison with 10^(e0+1) and its rounding-up check: a
    // value at or above 10^(e0+1) scales to >= 10^D - 0.5 (both powers are correctly rounded),
    // one below it reaches 10^D only by rounding up, and cannot do so twice (a < 2 10^(e0+1)).
    const __m512i j0 = _mm512_sub_epi64(set64x8(23), e0);
    const __mmask8 over = _mm512_cmpgt_epi64_mask(round_half_up(a, window64(pow10w, j0)),
                                                  set64x8(static_cast<std::int64_t>(kPow10U64[D]) - 1));
    const __m512i e = _mm512_mask_add_epi64(e0, over, e0, set64x8(1));
    const __m512i m = round_half_up(a, window64(pow10w, _mm512_sub_epi64(set64x8(23), e)));
    const __mmask8 in_window = _mm512_cmplt_epu64_mask(_mm512_sub_epi64(j0, set64x8(1)), set64x8(63));
    if (((in_window | zero) & lanes) != lanes) [[unlikely]] {  // a value outside the windows
      const std::size_t batch = left >= 8 ? 8 : left;
      for (std::size_t j = 0; j < batch; ++j) {
        *p++ = ',';
        p = write_one<D>(p, v[i + j]);
      }
      i += batch;
      continue;
    }
    // Digits (as fields_avx2), four numbers per register.
    __m512i rest, first = _mm512_setzero_si512();
    if constexpr (D == 9) {
      first = _mm512_srli_epi64(_mm512_mul_epu32(m, set64x8(1441151881)), 57);
      rest = _mm512_sub_epi64(m, _mm512_mul_epu32(first, set64x8(100000000)));
    } else {
      rest = _mm512_mul_epu32(m, set64x8(static_cast<std::int64_t>(kPow10U64[8 - D])));
    }
    const __m512i abcd = _mm512_srli_epi64(_mm512_mul_epu32(rest, set64x8(3518437209)), 45);
    const __m512i efgh = _mm512_sub_epi64(rest, _mm512_mul_epu32(abcd, set64x8(10000)));
    const __m512i w = _mm512_slli_epi64(_mm512_or_si512(abcd, _mm512_slli_epi64(efgh, 16)), 2);
    const __m512i lo4 = _mm512_setr_epi64(0, 0, 1, 1, 2, 2, 3, 3);
    const __m512i hi4 = _mm512_setr_epi64(4, 4, 5, 5, 6, 6, 7, 7);
    __m512i bA = digit_lanes4(w, lo4), bB = digit_lanes4(w, hi4);
    if constexpr (D == 9) {
      bA = _mm512_or_si512(_mm512_bslli_epi128(bA, 1),
                           _mm512_maskz_permutexvar_epi64(0x55, lo4, first));
      bB = _mm512_or_si512(_mm512_bslli_epi128(bB, 1),
                           _mm512_maskz_permutexvar_epi64(0x55, hi4, first));
    }
    // n per number: 1 + the last non-zero digit byte, from the 16 mask bits of its lane.
    const __m512i both = _mm512_mask_blend_epi64(
        0xF0, _mm512_set1_epi64(static_cast<long long>(_mm512_test_epi8_mask(bA, bA))),
        _mm512_set1_epi64(static_cast<long long>(_mm512_test_epi8_mask(bB, bB))));
    const __m512i chunk = _mm512_and_si512(
        _mm512_srlv_epi64(both, _mm512_setr_epi64(0, 16, 32, 48, 0, 16, 32, 48)), set64x8(0xFFFF));
    const __m512i n = _mm512_sub_epi64(set64x8(64), _mm512_lzcnt_epi64(chunk));
    // Layout id and length per number, as lanes: the packed LengthRules row of its class
    // (e + 4 when fixed, 13 scientific, 14 zero) from a 16-entry table in two registers.
    const __mmask8 neg_k = _mm512_movepi64_mask(bits) & ~zero;
    const __m512i neg = _mm512_maskz_set1_epi64(neg_k, 1);
    const __m512i e4 = _mm512_add_epi64(e, set64x8(4));
    __m512i cls = _mm512_mask_blend_epi64(_mm512_cmplt_epu64_mask(e4, set64x8(D + 4)), set64x8(13), e4);
    cls = _mm512_mask_mov_epi64(cls, zero, set64x8(14));
    const __m512i rule = _mm512_permutex2var_epi64(kPackedRules<D>.lo, cls, kPackedRules<D>.hi);
    const __m512i byte = set64x8(0xFF);
    const __m512i r_t = _mm512_and_si512(rule, byte);
    const __m512i r_b = _mm512_and_si512(_mm512_srli_epi64(rule, 8), byte);
    const __m512i r_c = _mm512_and_si512(_mm512_srli_epi64(rule, 16), byte);
    const __m512i r_id = _mm512_and_si512(_mm512_srli_epi64(rule, 24), byte);
    const __mmask8 per_digit = _mm512_test_epi64_mask(rule, set64x8(std::int64_t{1} << 32));
    // len = 1 + neg + (n > t ? n + b : c); id = id + neg + 2 (n - 1) for the scientific rows
    __m512i len = _mm512_mask_blend_epi64(_mm512_cmpgt_epi64_mask(n, r_t), r_c, _mm512_add_epi64(n, r_b));
    len = _mm512_maskz_mov_epi64(lanes, _mm512_add_epi64(_mm512_add_epi64(len, neg), set64x8(1)));
    __m512i id = _mm512_mask_add_epi64(r_id, per_digit, r_id,
                                       _mm512_slli_epi64(_mm512_sub_epi64(n, set64x8(1)), 1));
    id = _mm512_maskz_mov_epi64(lanes, _mm512_add_epi64(id, neg));
    _mm512_store_si512(ids, id);
    // Exponent characters (sign, tens, ones) in bytes 13..15 of each lane: the dword of
    // kExponentChars for e in [-40, 23], from its four registers.
    const __m512i ei = _mm512_castsi256_si512(_mm512_cvtepi64_epi32(_mm512_add_epi64(e, set64x8(40))));
    const __m512i ech = _mm512_mask_blend_epi32(
        _mm512_test_epi32_mask(ei, _mm512_set1_epi32(32)),
        _mm512_permutex2var_epi32(kExponentChars.q[0], ei, kExponentChars.q[1]),
        _mm512_permutex2var_epi32(kExponentChars.q[2], ei, kExponentChars.q[3]));
    const __m512i ascii0 = _mm512_set1_epi8('0');
    bA = _mm512_mask_permutexvar_epi32(_mm512_add_epi8(bA, ascii0), 0x8888,
                                       _mm512_setr_epi32(0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3), ech);
    bB = _mm512_mask_permutexvar_epi32(_mm512_add_epi8(bB, ascii0), 0x8888,
                                       _mm512_setr_epi32(0, 0, 0, 4, 0, 0, 0, 5, 0, 0, 0, 6, 0, 0, 0, 7), ech);
    // Lengths as bytes, broadcast over each number's lane (qword j -> lane j of its half).
    const __m512i sel = _mm512_set_epi8(
        24, 24, 24, 24, 24, 24, 24, 24, 24, 24, 24, 24, 24, 24, 24, 24,  //
        16, 16, 16, 16, 16, 16, 16, 16, 16, 16, 16, 16, 16, 16, 16, 16,  //
        8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8,                  //
        0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0);
    p = emit4(p, bA, ids, _mm512_permutexvar_epi8(sel, len));
    p = emit4(p, bB, ids + 4,
              _mm512_permutexvar_epi8(_mm512_add_epi8(sel, _mm512_set1_epi8(32)), len));
    i += left >= 8 ? 8 : left;
  }
  return p;
}

}  // namespace

FieldsWriter avx512_fields_writer(int digits) {
  static const bool available =
      __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
      __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512vbmi") &&
      __builtin_cpu_supports("avx512vbmi2") && __builtin_cpu_supports("bmi2");
  if (!available) return nullptr;
  switch (digits) {
    case 3: return &fields_avx512<3>;
    case 4: return &fields_avx512<4>;
    case 5: return &fields_avx512<5>;
    case 6: return &fields_avx512<6>;
    case 7: return &fields_avx512<7>;
    case 8: return &fields_avx512<8>;
    case 9: return &fields_avx512<9>;
    default: return nullptr;
  }
}

FieldsWriter avx2_fields_writer(int digits) {
  static const bool available = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi2");
  if (!available) return nullptr;
  switch (digits) {
    case 3: return &fields_avx2<3>;
    case 4: return &fields_avx2<4>;
    case 5: return &fields_avx2<5>;
    case 6: return &fields_avx2<6>;
    case 7: return &fields_avx2<7>;
    case 8: return &fields_avx2<8>;
    case 9: return &fields_avx2<9>;
    default: return nullptr;
  }
}

}  // namespace evtol::record::detail

#else

namespace evtol::record::detail {
FieldsWriter avx2_fields_writer(int /*digits*/) { return nullptr; }
FieldsWriter avx512_fields_writer(int /*digits*/) { return nullptr; }
}  // namespace evtol::record::detail

#endif
