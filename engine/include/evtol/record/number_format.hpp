#pragma once
// Fast decimal formatting of doubles for the time series (the control model writes ~0.8 M numbers
// per simulated route at 500 Hz, so the formatter bounds its real-time factor).
#include <cstddef>

namespace evtol::record {

/// Most characters write_significant() writes for one number ("-1.23456789012345678e-308").
inline constexpr std::size_t kMaxNumberChars = 32;

/// Writes `x` rounded to `digits` significant decimal digits (1..17) at `out`, like printf's
/// "%.<digits>g": no trailing zeros, fixed notation for 1e-4 <= |x| < 10^digits, scientific
/// ("1.5e-07", "-3e+12") otherwise; "0", "nan", "inf", "-inf" for the special values. digits >= 17
/// writes the shortest representation that round-trips exactly (std::to_chars). Returns the end
/// of what was written (no terminator). `out` must have room for kMaxNumberChars characters: the
/// fast path copies whole 16-byte digit fields and leaves scratch bytes past the returned end.
///
/// For digits <= 12 and 1e-271 < |x| < 1e301 the value is multiplied by the correctly
/// rounded double 10^k (exact for 0 <= k <= 22), rounded to an integer and printed from it,
/// several times faster than std::to_chars: the printed value is within one unit in the last
/// printed digit of x, and it is the correctly rounded one except within about two ulps of a
/// decimal tie. Other cases use std::to_chars.
char* write_significant(char* out, double x, int digits);

}  // namespace evtol::record
