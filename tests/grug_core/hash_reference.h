#pragma once

// Exact reference for the GrUG hash: floor((x + 1) / 2 * N) clamped to [0, N-1], evaluated
// with integer arithmetic on the float's value M * 2^-k (no floating point, no shifter/sticky
// structure like the datapath's). Independent of models/grug_core/grug_hash.h by construction.

#include <cstdint>

namespace grug_test {

/// Exact cell of x (bit pattern `bits`, finite, |x| <= 1) in an n-cell axis.
inline uint32_t reference_cell(uint32_t bits, uint32_t n) {
  const bool negative = (bits >> 31) != 0;
  const uint32_t exponent = (bits >> 23) & 0xFFu;
  const uint32_t fraction = bits & 0x7FFFFFu;
  // |x| = m * 2^-k exactly; denormals have exponent 1 - 127 without the hidden one.
  const uint64_t m = exponent == 0 ? fraction : (fraction | (1u << 23));
  const int k = exponent == 0 ? 149 : 150 - static_cast<int>(exponent);
  uint32_t cell;
  if (m == 0) {
    cell = n / 2;
  } else if (k > 100) {
    // |x| < 2^24 * 2^-101: 0 < |x| * n / 2 < 1, so (x + 1) / 2 * n lies strictly between
    // n/2 - 1 and n/2 + 1 on x's side of n/2.
    cell = negative ? n / 2 - 1 : n / 2;
  } else {
    // (x + 1) / 2 * n = (2^k +- m) * n / 2^(k+1); the numerator is >= 0 because |x| <= 1 and
    // below 2^110, so it is exact in 128 bits; dividing the non-negative integer by the power
    // of two 2^(k+1) with a right shift is the exact floor.
    using u128 = unsigned __int128;
    const u128 one = u128{1} << k;
    const u128 numerator = (negative ? one - m : one + m) * n;
    cell = static_cast<uint32_t>(numerator >> (k + 1));
  }
  return cell > n - 1 ? n - 1 : cell;
}

} // namespace grug_test
