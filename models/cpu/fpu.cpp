#include "models/cpu/fpu.h"

#include <cmath>

namespace cpu::fp {

namespace {

constexpr uint32_t MAX_FINITE = 0x7f7fffffu;
constexpr uint32_t INF = 0x7f800000u;

/// Whether rounding the magnitude up is right for `rm`, given how the discarded part compares
/// with half an ulp (`cmp` -1/0/+1; -1 also when nothing was discarded) and whether it was
/// non-zero.
bool rounds_up(unsigned rm, bool neg, bool odd, int cmp, bool inexact) {
  switch (rm) {
  case RNE:
    return cmp > 0 || (cmp == 0 && odd);
  case RMM:
    return cmp >= 0;
  case RTZ:
    return false;
  case RDN:
    return inexact && neg;
  case RUP:
    return inexact && !neg;
  default:
    return false;
  }
}

/// Drops `shift` low bits of `m`; `sticky` says bits below m were non-zero.
uint64_t drop_bits(uint64_t m, int shift, bool sticky, unsigned rm, bool neg, bool& inexact) {
  uint64_t kept;
  int cmp;
  if (shift >= 64) {
    kept = 0;
    inexact = m != 0 || sticky;
    cmp = -1;
  } else if (shift <= 0) {
    kept = m;
    inexact = sticky;
    cmp = -1;
  } else {
    kept = m >> shift;
    const uint64_t rem = m & ((uint64_t{1} << shift) - 1);
    const uint64_t half = uint64_t{1} << (shift - 1);
    inexact = rem != 0 || sticky;
    cmp = rem > half || (rem == half && sticky) ? 1 : (rem == half ? 0 : -1);
  }
  return kept + (rounds_up(rm, neg, kept & 1, cmp, inexact) ? 1 : 0);
}

uint32_t overflow_result(unsigned rm, bool neg) {
  const uint32_t sign = neg ? 0x80000000u : 0;
  switch (rm) {
  case RTZ:
    return sign | MAX_FINITE;
  case RDN:
    return sign | (neg ? INF : MAX_FINITE);
  case RUP:
    return sign | (neg ? MAX_FINITE : INF);
  default:
    return sign | INF;
  }
}

#if defined(__SSE2__)
struct HostRounding {
  explicit HostRounding(unsigned rm) : saved(_mm_getcsr()) {
    static constexpr uint32_t RC[] = {0u, 3u, 1u, 2u, 3u}; // RNE RTZ RDN RUP, RMM via RTZ
    _mm_setcsr((saved & ~0x603fu) | (RC[rm] << 13));
  }
  uint32_t flags() const { return host_to_fflags(_mm_getcsr()); }
  ~HostRounding() { _mm_setcsr(saved & ~0x3fu); }
  uint32_t saved;
};
#else
struct HostRounding {
  explicit HostRounding(unsigned rm) : saved(std::fegetround()) {
    static constexpr int MODES[] = {FE_TONEAREST, FE_TOWARDZERO, FE_DOWNWARD, FE_UPWARD,
                                    FE_TOWARDZERO};
    std::feclearexcept(FE_ALL_EXCEPT);
    std::fesetround(MODES[rm]);
  }
  uint32_t flags() const { return host_to_fflags(std::fetestexcept(FE_ALL_EXCEPT)); }
  ~HostRounding() {
    std::fesetround(saved);
    std::feclearexcept(FE_ALL_EXCEPT);
  }
  int saved;
};
#endif

void fma_operands(Arith op, uint32_t& a, uint32_t& c) {
  if (op == Arith::NMSUB || op == Arith::NMADD)
    a ^= 0x80000000u;
  if (op == Arith::MSUB || op == Arith::NMADD)
    c ^= 0x80000000u;
}

uint32_t host_float_op(Arith op, uint32_t a, uint32_t b, uint32_t c) {
  float fa = as_float(a), fb = as_float(b), fc = as_float(c);
  GRUG_FP_BARRIER(fa);
  GRUG_FP_BARRIER(fb);
  GRUG_FP_BARRIER(fc);
  float r;
  switch (op) {
  case Arith::ADD:
    r = fa + fb;
    break;
  case Arith::SUB:
    r = fa - fb;
    break;
  case Arith::MUL:
    r = fa * fb;
    break;
  case Arith::DIV:
    r = fa / fb;
    break;
  case Arith::SQRT:
    r = host_sqrt(fa);
    break;
  case Arith::CVT_S_W: {
    int32_t v = static_cast<int32_t>(a);
    asm volatile("" : "+r"(v));
    r = static_cast<float>(v);
    break;
  }
  case Arith::CVT_S_WU: {
    uint32_t v = a;
    asm volatile("" : "+r"(v));
    r = static_cast<float>(v);
    break;
  }
  default:
    r = std::fma(fa, fb, fc);
    break;
  }
  GRUG_FP_BARRIER(r);
  return as_bits(r);
}

double host_double_op(Arith op, uint32_t a, uint32_t b, uint32_t c) {
  // Only the operands the operation reads are widened: widening a signalling NaN raises NV, so
  // the integer conversions' bits and fsqrt's unused rs2 register (f[0]) must stay out of it.
  if (op == Arith::CVT_S_W || op == Arith::CVT_S_WU) {
    double r = op == Arith::CVT_S_W ? static_cast<double>(static_cast<int32_t>(a)) : a;
    GRUG_FP_BARRIER(r);
    return r;
  }
  double da = as_float(a);
  GRUG_FP_BARRIER(da);
  if (op == Arith::SQRT) {
    double r = std::sqrt(da);
    GRUG_FP_BARRIER(r);
    return r;
  }
  double db = as_float(b);
  GRUG_FP_BARRIER(db);
  double r;
  switch (op) {
  case Arith::ADD:
    r = da + db;
    break;
  case Arith::SUB:
    r = da - db;
    break;
  case Arith::MUL:
    r = da * db;
    break;
  case Arith::DIV:
    r = da / db;
    break;
  default: {
    double dc = as_float(c);
    GRUG_FP_BARRIER(dc);
    r = std::fma(da, db, dc);
    break;
  }
  }
  GRUG_FP_BARRIER(r);
  return r;
}

} // namespace

uint32_t round_to_single(double v, bool sticky, unsigned rm, uint32_t& fflags) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  const bool neg = bits >> 63;
  int e = static_cast<int>((bits >> 52) & 0x7ff) - 1023;
  const uint64_t m = (bits & ((uint64_t{1} << 52) - 1)) | (uint64_t{1} << 52); // v = m * 2^(e-52)
  const int lsb = (e < -126 ? -126 : e) - 23;
  bool inexact = false;
  uint64_t kept = drop_bits(m, lsb - (e - 52), sticky, rm, neg, inexact);

  // Tininess after rounding: the result rounded to 24 bits with an unbounded exponent
  // is below 2^-126.
  bool tiny = e < -127;
  if (e == -127) {
    bool unused = false;
    tiny = drop_bits(m, 29, sticky, rm, neg, unused) < (uint64_t{1} << 24);
  }
  if (inexact)
    fflags |= NX;
  if (tiny && inexact)
    fflags |= UF;

  const uint32_t sign = neg ? 0x80000000u : 0;
  if (e < -126)
    return sign | static_cast<uint32_t>(kept); // 2^23 encodes the smallest normal
  if (kept == (uint64_t{1} << 24)) {
    kept >>= 1;
    ++e;
  }
  if (e > 127) {
    fflags |= OF | NX;
    return overflow_result(rm, neg);
  }
  return sign | (static_cast<uint32_t>(e + 127) << 23) | (static_cast<uint32_t>(kept) & 0x7fffffu);
}

uint32_t arith_rounded(Arith op, uint32_t a, uint32_t b, uint32_t c, unsigned rm,
                       uint32_t& fflags) {
  const bool is_fma =
      op == Arith::MADD || op == Arith::MSUB || op == Arith::NMSUB || op == Arith::NMADD;
  if (is_fma) {
    fma_operands(op, a, c);
    fflags |= fma_extra_invalid(a, b);
  }
  if (rm != RMM) {
    uint32_t r;
    {
      HostRounding mode(rm);
      r = host_float_op(op, a, b, c);
      fflags |= mode.flags();
    }
    return (op == Arith::CVT_S_W || op == Arith::CVT_S_WU) ? r : canonical(r);
  }
  // RMM: the exact result truncated to double precision (RTZ) plus a sticky bit, then
  // rounded to single in software.
  double r;
  uint32_t flags;
  {
    HostRounding mode(RTZ);
    r = host_double_op(op, a, b, c);
    flags = mode.flags();
  }
  fflags |= flags & (NV | DZ);
  if (std::isnan(r))
    return CANONICAL_NAN;
  if (std::isinf(r))
    return std::signbit(r) ? 0xff800000u : INF;
  if (r == 0)
    return std::signbit(r) ? 0x80000000u : 0u;
  return round_to_single(r, flags & NX, RMM, fflags);
}

uint32_t to_int(uint32_t a, unsigned rm, bool is_unsigned, uint32_t& fflags) {
  const bool neg = a >> 31;
  const uint32_t exp = (a >> 23) & 0xff, man = a & 0x7fffff;
  const uint32_t max_pos = is_unsigned ? 0xffffffffu : 0x7fffffffu;
  const uint32_t max_neg = is_unsigned ? 0u : 0x80000000u;
  if (exp == 0xff) {
    fflags |= NV;
    return (man != 0 || !neg) ? max_pos : max_neg;
  }
  // |a| = m * 2^sh
  const uint64_t m = exp ? (man | 0x800000u) : man;
  const int sh = (exp ? static_cast<int>(exp) : 1) - 150;
  uint64_t mag;
  bool inexact = false;
  if (sh >= 0)
    mag = sh > 40 ? (uint64_t{1} << 40) : m << sh; // anything >= 2^40 saturates alike
  else
    mag = drop_bits(m, -sh, false, rm, neg, inexact);
  bool invalid;
  uint32_t result;
  if (neg) {
    invalid = mag > (is_unsigned ? 0u : 0x80000000u);
    result = invalid ? max_neg : static_cast<uint32_t>(0u - static_cast<uint32_t>(mag));
  } else {
    invalid = mag > max_pos;
    result = invalid ? max_pos : static_cast<uint32_t>(mag);
  }
  if (invalid)
    fflags |= NV;
  else if (inexact)
    fflags |= NX;
  return result;
}

} // namespace cpu::fp
