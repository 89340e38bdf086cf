#pragma once
/// Exact unsigned 64-bit division by a divisor fixed at construction, for hot paths (cycle
/// conversions per bus transaction): a shift for a power of two, else a multiply-high
/// estimate with m = floor((2^64 - 1) / d), never above the quotient and at most one below
/// it, and one correction step.

#include <cstdint>

namespace vp {

class Divider {
public:
  /// `divisor` must be at least 1.
  explicit Divider(uint64_t divisor = 1)
      : m_divisor(divisor), m_inverse(~uint64_t{0} / divisor),
        m_shift((divisor & (divisor - 1)) == 0 ? static_cast<unsigned>(__builtin_ctzll(divisor))
                                               : NOT_A_POWER) {}

  uint64_t divisor() const { return m_divisor; }
  /// n / divisor, rounded down.
  uint64_t quotient(uint64_t n) const {
    if (m_shift != NOT_A_POWER)
      return n >> m_shift;
    auto q = static_cast<uint64_t>((static_cast<unsigned __int128>(n) * m_inverse) >> 64);
    if (n - q * m_divisor >= m_divisor)
      ++q;
    return q;
  }
  /// (n + divisor - 1) / divisor, with the same wrap-around as that expression.
  uint64_t ceil_quotient(uint64_t n) const { return quotient(n + m_divisor - 1); }

private:
  static constexpr unsigned NOT_A_POWER = 64;
  uint64_t m_divisor;
  uint64_t m_inverse;
  unsigned m_shift; // log2(divisor), or NOT_A_POWER
};

} // namespace vp
