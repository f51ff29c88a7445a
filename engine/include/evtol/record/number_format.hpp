#pragma once
// Fast decimal formatting of doubles for the time series (the control model writes ~0.8 M numbers
// per simulated route at 500 Hz, so the formatter bounds its real-time factor).
#include <cstddef>

namespace evtol::record {

/// Room write_significant() needs at `out` for one number: at most 25 characters are written
/// ("-1.2345678901234567e-308"), but the fast path stores whole 8- and 16-byte blocks and may
/// leave scratch bytes up to here past the returned end.
inline constexpr std::size_t kMaxNumberChars = 48;

/// Writes `x` rounded to `digits` significant decimal digits (1..17) at `out`, like printf's
/// "%.<digits>g": no trailing zeros, fixed notation for 1e-4 <= |x| < 10^digits, scientific
/// ("1.5e-07", "-3e+12") otherwise; "0", "nan", "inf", "-inf" for the special values. digits >= 17
/// writes the shortest representation that round-trips exactly (std::to_chars' text; for
/// multiples of 1e-6 between 1e-3 and 1e5, such as simulation times, without calling it). Returns
/// the end of what was written (no terminator). `out` must have room for kMaxNumberChars
/// characters.
///
/// For digits <= 12 and 1e-271 < |x| < 1e301 the value is multiplied by the correctly
/// rounded double 10^k (exact for 0 <= k <= 22), rounded to an integer and printed from it in
/// SWAR lanes, branch-free but for the layout (about 45 instructions, ~10x fewer than
/// std::to_chars): the printed value is within one unit in the last
/// printed digit of x, and it is the correctly rounded one except within about two ulps of a
/// decimal tie. Other cases use std::to_chars.
char* write_significant(char* out, double x, int digits);

}  // namespace evtol::record
