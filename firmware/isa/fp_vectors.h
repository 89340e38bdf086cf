/* The F and M differential vectors: every F operation in every rounding mode (the five static
   ones, and DYN under each of the five frm values) and every M operation, each on FPV_N
   operand sets, recorded as (result bits, fflags). fp_vectors.c runs them on a RISC-V hart;
   its three front ends run it on the host core (firmware/tests/fp_vectors_host.c), on SIMT
   lanes (firmware/simt/tests/fp_vectors_kernel.c) and under QEMU's Linux user mode, whose
   softfloat is the reference (firmware/tests/fp_vectors_linux.c).
   tests/support/fp_reference.h compares the records.

   The operands are a pure function of (operation, vector, operand), in integer C only, so a
   hart computes them with no F instruction and the host-side comparison can name them. They
   are biased to the cases that break implementations: zeros, infinities, quiet and signalling
   NaNs with payloads, subnormals and the normal limits, sparse mantissas (exact ties), values
   at integer and saturation boundaries for the conversions, near-cancelling addends for the
   additions and the fused multiply-adds, and the M extension's overflow and zero divisors.
   Shared by C (firmware) and C++ (tests): no F code, no library calls. */
#ifndef GRUG_FP_VECTORS_H
#define GRUG_FP_VECTORS_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Operand sets per group. */
#define FPV_N 1024u
/* Selects the operand sets (a build with another value draws other ones). */
#ifndef FPV_SALT
#define FPV_SALT 0x1234567u
#endif

/* Operations with a rounding mode (rm field), then those without. */
enum {
  FPV_FADD,
  FPV_FSUB,
  FPV_FMUL,
  FPV_FDIV,
  FPV_FSQRT,
  FPV_FMADD,
  FPV_FMSUB,
  FPV_FNMSUB,
  FPV_FNMADD,
  FPV_FCVT_W_S,
  FPV_FCVT_WU_S,
  FPV_FCVT_S_W,
  FPV_FCVT_S_WU,
  FPV_RM_OPS, /* the operations above take a rounding mode */
  FPV_FMIN = FPV_RM_OPS,
  FPV_FMAX,
  FPV_FSGNJ,
  FPV_FSGNJN,
  FPV_FSGNJX,
  FPV_FEQ,
  FPV_FLT,
  FPV_FLE,
  FPV_FCLASS,
  FPV_MUL,
  FPV_MULH,
  FPV_MULHSU,
  FPV_MULHU,
  FPV_DIV,
  FPV_DIVU,
  FPV_REM,
  FPV_REMU,
  FPV_OPS
};

/* Rounding variants of an FPV_RM_OPS operation: 0-4 the static modes RNE RTZ RDN RUP RMM
   (frm then holds another mode, which they must ignore), 5-9 DYN with frm = 0-4. */
#define FPV_VARIANTS 10u
#define FPV_GROUPS (FPV_RM_OPS * FPV_VARIANTS + (FPV_OPS - FPV_RM_OPS))
#define FPV_RECORDS (FPV_GROUPS * FPV_N)

typedef struct {
  uint32_t result; /* f or x destination bits */
  uint32_t flags;  /* fflags raised by the one instruction */
} FpvRecord;

/* Group g's operation and rounding variant (0 for the operations without one). */
static inline uint32_t fpv_group_op(uint32_t g) {
  return g < FPV_RM_OPS * FPV_VARIANTS ? g / FPV_VARIANTS : g - FPV_RM_OPS * (FPV_VARIANTS - 1u);
}
static inline uint32_t fpv_group_variant(uint32_t g) {
  return g < FPV_RM_OPS * FPV_VARIANTS ? g % FPV_VARIANTS : 0u;
}
/* The frm value a variant runs under (static variants: a different mode than their own). */
static inline uint32_t fpv_variant_frm(uint32_t v) {
  return v < 5u ? (v + 2u) % 5u : v - 5u;
}

/* How an operation reads its operands. */
enum { FPV_F1, FPV_F2, FPV_F3, FPV_X1, FPV_X2 };
static inline uint32_t fpv_op_kind(uint32_t op) {
  switch (op) {
  case FPV_FSQRT:
  case FPV_FCVT_W_S:
  case FPV_FCVT_WU_S:
  case FPV_FCLASS:
    return FPV_F1;
  case FPV_FMADD:
  case FPV_FMSUB:
  case FPV_FNMSUB:
  case FPV_FNMADD:
    return FPV_F3;
  case FPV_FCVT_S_W:
  case FPV_FCVT_S_WU:
    return FPV_X1;
  default:
    return op >= FPV_MUL ? FPV_X2 : FPV_F2;
  }
}

/* A 32-bit mix (the murmur3 finaliser). */
static inline uint32_t fpv_mix(uint32_t x) {
  x ^= x >> 16;
  x *= 0x85ebca6bu;
  x ^= x >> 13;
  x *= 0xc2b2ae35u;
  x ^= x >> 16;
  return x;
}

static const uint32_t FPV_SPECIAL_F[] = {
    0x00000000u, 0x80000000u, 0x7f800000u, 0xff800000u, /* zeros, infinities */
    0x7fc00000u, 0xffc00000u, 0x7fc00001u, 0xfff0f0f0u, /* quiet NaNs */
    0x7f800001u, 0xff800001u, 0x7fa00000u, 0xffbfffffu, /* signalling NaNs */
    0x00000001u, 0x80000001u, 0x007fffffu, 0x807fffffu, /* subnormal limits */
    0x00800000u, 0x80800000u, 0x7f7fffffu, 0xff7fffffu, /* normal limits */
    0x3f800000u, 0xbf800000u, 0x3f000000u, 0x40000000u, /* 1 -1 0.5 2 */
    0x3fc00000u, 0xbfc00000u, 0x40200000u, 0x3f7fffffu, /* 1.5 -1.5 2.5, 1 - ulp */
    0x4b800000u, 0x4b7fffffu, 0x4effffffu, 0x4f000000u, /* 2^24, 2^24 - 1, 2^31 - 128, 2^31 */
    0xcf000000u, 0xcf000001u, 0x4f7fffffu, 0x4f800000u, /* -2^31, below it, 2^32 - 256, 2^32 */
    0xbf000000u, 0xbf7fffffu, 0x33800000u, 0x34000000u, /* -0.5, -(1 - ulp), 2^-24, 2^-23 */
};
static const uint32_t FPV_SPECIAL_X[] = {
    0u,          1u,          0xffffffffu, 2u,          0xfffffffeu, 0x80000000u,
    0x7fffffffu, 0x80000001u, 0x00ffffffu, 0x01000000u, 0x01000001u, 0x01000003u,
    0x7fffffc0u, 0x7fffff80u, 0x7fffffbfu, 0x80000080u, 0x80000040u, 0xff000001u,
    0x0000ffffu, 0x00010000u, 0xffff0000u, 0x55555555u, 0xaaaaaaaau, 3u,
};
#define FPV_COUNT(a) ((uint32_t)(sizeof(a) / sizeof((a)[0])))

/* A float operand from hash h: one of the classes above. */
static inline uint32_t fpv_float_from(uint32_t h) {
  const uint32_t r = fpv_mix(h), r2 = fpv_mix(h ^ 0x68e31da4u), sign = r2 & 0x80000000u;
  switch (h & 15u) {
  case 0:
  case 1:
  case 2:
    return FPV_SPECIAL_F[(h >> 4) % FPV_COUNT(FPV_SPECIAL_F)];
  case 3:
    return r; /* any bits */
  case 4:     /* subnormal or the smallest normals */
    return sign | ((r % 3u) << 23) | (r2 & 0x7fffffu) >> (r >> 28);
  case 5: /* near overflow */
    return sign | ((251u + r % 4u) << 23) | (r2 & 0x7fffffu);
  case 6:
  case 7: /* sparse mantissa: exact ties in sums, products and conversions */
    return sign | ((97u + r % 61u) << 23) | (r2 & fpv_mix(r2) & fpv_mix(r) & 0x7fffffu);
  case 8:
  case 9: /* at the integer boundaries of the conversions: 0.25 to 2^33, to the half or not */
  {
    const uint32_t e = 125u + r % 36u;
    uint32_t m = r2 & 0x7fffffu;
    if ((r >> 8) & 1u && e < 150u) /* keep the bits down to the half bit: an integer or a tie */
      m &= ~((1u << (149u - e)) - 1u);
    return sign | (e << 23) | m;
  }
  default: /* moderate magnitudes, 2^-30 to 2^30 */
    return sign | ((97u + r % 61u) << 23) | (r2 & 0x7fffffu);
  }
}

/* -(a * b) truncated to 24 significant bits, for a near-cancelling fused addend; 0 when a or
   b is not normal or the product leaves the normal range. Integer arithmetic only. */
static inline uint32_t fpv_negated_product(uint32_t a, uint32_t b) {
  const uint32_t ea = (a >> 23) & 0xffu, eb = (b >> 23) & 0xffu;
  if (ea == 0u || ea == 0xffu || eb == 0u || eb == 0xffu)
    return 0u;
  const uint64_t p = (uint64_t)((a & 0x7fffffu) | 0x800000u) * ((b & 0x7fffffu) | 0x800000u);
  const int top = (int)(p >> 47);
  const int32_t e = (int32_t)ea + (int32_t)eb - 127 + top;
  if (e < 1 || e > 254)
    return 0u;
  const uint32_t m = (uint32_t)(p >> (23 + top)) & 0x7fffffu;
  return (((a ^ b) & 0x80000000u) ^ 0x80000000u) | ((uint32_t)e << 23) | m;
}

/* Operand k (0-2) of vector i of operation op, as bits (float or integer). */
static inline uint32_t fpv_operand(uint32_t op, uint32_t i, uint32_t k) {
  const uint32_t h = fpv_mix(i * 0x9e3779b9u ^ fpv_mix(op * 3u + k + FPV_SALT));
  const uint32_t kind = fpv_op_kind(op);
  if (kind == FPV_X1 || kind == FPV_X2) {
    const uint32_t r = fpv_mix(h ^ 0x3c6ef372u);
    switch (h & 7u) {
    case 0:
    case 1:
    case 2:
      return FPV_SPECIAL_X[(h >> 4) % FPV_COUNT(FPV_SPECIAL_X)];
    case 3:
    case 4: /* any magnitude */
      return r >> (h >> 27);
    case 5: /* negative, any magnitude */
      return (uint32_t) - (int32_t)(r >> (h >> 27));
    case 6: /* trailing zeros: exact conversions and ties */
      return r & ~((1u << ((h >> 27) & 15u)) - 1u);
    default:
      return r;
    }
  }
  /* Near-cancelling second operands of fadd/fsub and addends of the fused operations. */
  if ((h & 0x70u) == 0x10u) {
    if (k == 1u && (op == FPV_FADD || op == FPV_FSUB)) {
      const uint32_t a = fpv_operand(op, i, 0u);
      const uint32_t flip = op == FPV_FADD ? 0x80000000u : 0u;
      return (a ^ flip) + ((h >> 8) & 7u) - 3u;
    }
    if (k == 2u && kind == FPV_F3) {
      /* fmadd and fnmadd add c to -(a * b) or its negation, fmsub and fnmsub subtract it. */
      const uint32_t c = fpv_negated_product(fpv_operand(op, i, 0u), fpv_operand(op, i, 1u));
      const uint32_t flip = op == FPV_FMSUB || op == FPV_FNMSUB ? 0x80000000u : 0u;
      if (c)
        return (c ^ flip) + ((h >> 8) & 3u) - 1u;
    }
  }
  return fpv_float_from(h);
}

/* fp_vectors.c: records vectors first, first + stride, ... < FPV_N of every group into
   out[group * FPV_N + vector]; frm is 0 afterwards. */
void fpv_run(uint32_t first, uint32_t stride, FpvRecord* out);

#ifdef __cplusplus
}
#endif

#endif
