#pragma once
/// IEEE-754 single precision for the F extension. The default rounding mode (RNE) runs on the
/// host FPU; exception flags are read from the host status register after each operation and
/// accrued into HartState::fflags. RTZ/RDN/RUP set the host rounding mode around one
/// operation; RMM is exact software rounding from an RTZ double result (fpu.cpp).
/// Invariant kept by fp_enter(): host sticky flags are a subset of the hart's fflags, so
/// the simulator's own float math can never leak into a guest's flags. The RNE operations
/// take EXACT = false to leave the flags to the caller: a group of them (a warp instruction's
/// lanes) between flags_begin() and host_raised_outside() shares one pair of status-register
/// reads.

#include "models/cpu/hart_state.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <immintrin.h>
#define GRUG_FP_BARRIER(v) asm volatile("" : "+x"(v))
#else
#include <cfenv>
#define GRUG_FP_BARRIER(v) asm volatile("" : "+r"(v))
#endif

namespace cpu::fp {

constexpr uint32_t NX = 1, UF = 2, OF = 4, DZ = 8, NV = 16;
constexpr uint32_t CANONICAL_NAN = 0x7fc00000u;
enum Rm : unsigned { RNE = 0, RTZ = 1, RDN = 2, RUP = 3, RMM = 4, DYN = 7 };

inline float as_float(uint32_t b) {
  float f;
  std::memcpy(&f, &b, 4);
  return f;
}
inline uint32_t as_bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}
inline bool is_nan(uint32_t b) {
  return (b & 0x7fffffffu) > 0x7f800000u;
}
inline bool is_snan(uint32_t b) {
  return is_nan(b) && !(b & 0x00400000u);
}
inline uint32_t canonical(uint32_t b) {
  return is_nan(b) ? CANONICAL_NAN : b;
}

#if defined(__SSE2__)
/// MXCSR flag bits (IE DE ZE OE UE PE) -> RISC-V fflags; DE (denormal operand) is not IEEE.
__attribute__((always_inline)) inline uint32_t host_to_fflags(uint32_t mxcsr) {
  return ((mxcsr & 0x01) << 4) | ((mxcsr & 0x04) << 1) | ((mxcsr & 0x08) >> 1) |
         ((mxcsr & 0x10) >> 3) | ((mxcsr & 0x20) >> 5);
}
inline void fp_enter(const HartState& s) {
  const uint32_t c = _mm_getcsr();
  if (host_to_fflags(c) & ~s.fflags)
    _mm_setcsr(c & ~0x3fu);
}
inline void fp_leave(HartState& s) {
  s.fflags |= host_to_fflags(_mm_getcsr());
}
/// The host status-register flag bits of `fflags` (a group's flag set, computed once).
inline uint32_t host_flag_bits(uint32_t fflags) {
  return ((fflags & NV) ? 0x01u : 0) | ((fflags & DZ) ? 0x04u : 0) | ((fflags & OF) ? 0x08u : 0) |
         ((fflags & UF) ? 0x10u : 0) | ((fflags & NX) ? 0x20u : 0);
}
/// Clears the host flags unless they are a subset of the flags `bits` (host_flag_bits()).
__attribute__((always_inline)) inline void flags_begin(uint32_t bits) {
  const uint32_t c = _mm_getcsr();
  if (c & 0x3du & ~bits)
    _mm_setcsr(c & ~0x3fu);
}
/// Whether the host raised a flag outside `bits` (host_flag_bits()) since flags_begin(bits).
__attribute__((always_inline)) inline bool host_raised_outside(uint32_t bits) {
  return _mm_getcsr() & 0x3du & ~bits;
}
#else
inline uint32_t host_to_fflags(int e) {
  return ((e & FE_INVALID) ? NV : 0) | ((e & FE_DIVBYZERO) ? DZ : 0) |
         ((e & FE_OVERFLOW) ? OF : 0) | ((e & FE_UNDERFLOW) ? UF : 0) | ((e & FE_INEXACT) ? NX : 0);
}
inline void fp_enter(const HartState&) {
  std::feclearexcept(FE_ALL_EXCEPT);
}
inline void fp_leave(HartState& s) {
  s.fflags |= host_to_fflags(std::fetestexcept(FE_ALL_EXCEPT));
}
inline uint32_t host_flag_bits(uint32_t fflags) {
  return fflags;
}
__attribute__((always_inline)) inline void flags_begin(uint32_t) {
  std::feclearexcept(FE_ALL_EXCEPT);
}
__attribute__((always_inline)) inline bool host_raised_outside(uint32_t fflags) {
  return host_to_fflags(std::fetestexcept(FE_ALL_EXCEPT)) & ~fflags;
}
#endif

/// Operations with a rounding mode that the slow path (fpu.cpp) implements.
enum class Arith : uint8_t {
  ADD,
  SUB,
  MUL,
  DIV,
  SQRT,
  MADD,
  MSUB,
  NMSUB,
  NMADD,
  CVT_S_W,
  CVT_S_WU
};

/// `op` rounded with `rm` in 1..4 (RTZ RDN RUP RMM); accrues flags into `fflags`. For
/// CVT_S_W[U] `a` is the integer operand.
uint32_t arith_rounded(Arith op, uint32_t a, uint32_t b, uint32_t c, unsigned rm, uint32_t& fflags);
/// Rounds a finite non-zero double that is the RTZ truncation of an exact value (`sticky`:
/// the exact value had further non-zero bits) to single precision with `rm` (0..4),
/// with tininess detected after rounding as RISC-V requires.
uint32_t round_to_single(double truncated, bool sticky, unsigned rm, uint32_t& fflags);

/// Default-rounding (RNE) arithmetic on the host FPU: op(a, b) between reading and accruing
/// the host flags (EXACT), or with the host flags left to the caller. The barriers keep the
/// operation between the two status-register accesses.
template <bool EXACT = true, typename F>
inline uint32_t rne(HartState& s, uint32_t a_bits, uint32_t b_bits, F&& op) {
  if constexpr (EXACT)
    fp_enter(s);
  float a = as_float(a_bits), b = as_float(b_bits);
  GRUG_FP_BARRIER(a);
  GRUG_FP_BARRIER(b);
  float r = op(a, b);
  GRUG_FP_BARRIER(r);
  if constexpr (EXACT)
    fp_leave(s);
  return canonical(as_bits(r));
}
/// Integer to single in RNE on the host FPU.
template <bool EXACT = true, typename I>
inline uint32_t rne_from_int(HartState& s, I v) {
  if constexpr (EXACT)
    fp_enter(s);
  asm volatile("" : "+r"(v));
  float r = static_cast<float>(v);
  GRUG_FP_BARRIER(r);
  if constexpr (EXACT)
    fp_leave(s);
  return as_bits(r);
}

inline float host_sqrt(float a) {
#if defined(__SSE2__)
  return _mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(a)));
#else
  return __builtin_sqrtf(a);
#endif
}

/// NV for inf * 0 (+ anything, a quiet NaN addend included).
inline uint32_t fma_extra_invalid(uint32_t a, uint32_t b) {
  const uint32_t ma = a & 0x7fffffffu, mb = b & 0x7fffffffu;
  return ((ma == 0x7f800000u && mb == 0) || (ma == 0 && mb == 0x7f800000u)) ? NV : 0;
}

/// fma(a, b, c) with one rounding; NV also for inf*0 + qNaN (RISC-V requires it). EXACT as
/// for rne().
template <bool EXACT = true>
inline uint32_t fma_rne(HartState& s, uint32_t a, uint32_t b, uint32_t c) {
  if constexpr (EXACT)
    fp_enter(s);
  float fa = as_float(a), fb = as_float(b), fc = as_float(c);
  GRUG_FP_BARRIER(fa);
  GRUG_FP_BARRIER(fb);
  GRUG_FP_BARRIER(fc);
  float r = std::fma(fa, fb, fc);
  GRUG_FP_BARRIER(r);
  if constexpr (EXACT)
    fp_leave(s);
  const uint32_t bits = as_bits(r);
  if (is_nan(bits)) {
    s.fflags |= fma_extra_invalid(a, b);
    return CANONICAL_NAN;
  }
  return bits;
}

/// fcvt.w.s / fcvt.wu.s: round with `rm` (0..4), saturate, NV on NaN/out of range, else NX
/// when inexact. Integer-only code: no host flags involved.
uint32_t to_int(uint32_t a, unsigned rm, bool is_unsigned, uint32_t& fflags);

inline uint32_t fclass(uint32_t b) {
  const bool neg = b >> 31;
  const uint32_t exp = (b >> 23) & 0xff, man = b & 0x7fffff;
  if (exp == 0xff) {
    if (man == 0)
      return neg ? 1u << 0 : 1u << 7;
    return (man & 0x400000) ? 1u << 9 : 1u << 8;
  }
  if (exp == 0)
    return man == 0 ? (neg ? 1u << 3 : 1u << 4) : (neg ? 1u << 2 : 1u << 5);
  return neg ? 1u << 1 : 1u << 6;
}

/// feq (quiet: NV only for sNaN), flt/fle (signalling: NV for any NaN).
inline uint32_t feq(uint32_t a, uint32_t b, uint32_t& fflags) {
  if (is_nan(a) || is_nan(b)) {
    if (is_snan(a) || is_snan(b))
      fflags |= NV;
    return 0;
  }
  return as_float(a) == as_float(b);
}
inline uint32_t flt(uint32_t a, uint32_t b, uint32_t& fflags) {
  if (is_nan(a) || is_nan(b)) {
    fflags |= NV;
    return 0;
  }
  return as_float(a) < as_float(b);
}
inline uint32_t fle(uint32_t a, uint32_t b, uint32_t& fflags) {
  if (is_nan(a) || is_nan(b)) {
    fflags |= NV;
    return 0;
  }
  return as_float(a) <= as_float(b);
}

/// fmin/fmax (F 2.2): a NaN operand yields the other one, two NaNs the canonical NaN,
/// sNaN sets NV, -0 < +0.
inline uint32_t fminmax(uint32_t a, uint32_t b, bool is_max, uint32_t& fflags) {
  const bool na = is_nan(a), nb = is_nan(b);
  if (is_snan(a) || is_snan(b))
    fflags |= NV;
  if (na && nb)
    return CANONICAL_NAN;
  if (na)
    return b;
  if (nb)
    return a;
  if (((a | b) & 0x7fffffffu) == 0) // both zeros
    return is_max ? (a & b) : (a | b);
  const bool a_less = as_float(a) < as_float(b);
  return (a_less != is_max) ? a : b;
}

} // namespace cpu::fp
