/* F extension edge cases: rounding modes (static and dynamic), NaN rules, fmin/fmax,
   fcvt saturation, fclass, fsqrt, fused multiply-add with one rounding, fflags accrual.
   Exits 0, or the number of the first failing check. */
#include <stdint.h>
#include <stdlib.h>

#define NX 1u
#define UF 2u
#define OF 4u
#define DZ 8u
#define NV 16u
#define QNAN 0x7fc00000u

static int failed;

static uint32_t bits(float f) {
  union {
    float f;
    uint32_t u;
  } v = {.f = f};
  return v.u;
}
static float fl(uint32_t u) {
  union {
    uint32_t u;
    float f;
  } v = {.u = u};
  return v.f;
}
static uint32_t take_flags(void) {
  uint32_t f;
  __asm__ volatile("csrrw %0, fflags, zero" : "=r"(f));
  return f;
}
static void check(int n, uint32_t got, uint32_t expect, uint32_t flags, uint32_t expect_flags) {
  if (!failed && (got != expect || flags != expect_flags))
    failed = n;
}

#define OP2(insn, rm, a, b)                                                                        \
  ({                                                                                               \
    float r_;                                                                                      \
    __asm__ volatile(insn " %0, %1, %2, " rm : "=f"(r_) : "f"(fl(a)), "f"(fl(b)));                 \
    bits(r_);                                                                                      \
  })
#define OP2X(insn, a, b)                                                                           \
  ({                                                                                               \
    float r_;                                                                                      \
    __asm__ volatile(insn " %0, %1, %2" : "=f"(r_) : "f"(fl(a)), "f"(fl(b)));                      \
    bits(r_);                                                                                      \
  })
#define OP3(insn, rm, a, b, c)                                                                     \
  ({                                                                                               \
    float r_;                                                                                      \
    __asm__ volatile(insn " %0, %1, %2, %3, " rm : "=f"(r_) : "f"(fl(a)), "f"(fl(b)), "f"(fl(c))); \
    bits(r_);                                                                                      \
  })
#define TOINT(insn, rm, a)                                                                         \
  ({                                                                                               \
    uint32_t r_;                                                                                   \
    __asm__ volatile(insn " %0, %1, " rm : "=r"(r_) : "f"(fl(a)));                                 \
    r_;                                                                                            \
  })
#define FROMINT(insn, rm, a)                                                                       \
  ({                                                                                               \
    float r_;                                                                                      \
    __asm__ volatile(insn " %0, %1, " rm : "=f"(r_) : "r"(a));                                     \
    bits(r_);                                                                                      \
  })
#define CMP(insn, a, b)                                                                            \
  ({                                                                                               \
    uint32_t r_;                                                                                   \
    __asm__ volatile(insn " %0, %1, %2" : "=r"(r_) : "f"(fl(a)), "f"(fl(b)));                      \
    r_;                                                                                            \
  })
#define UNARY_X(insn, a)                                                                           \
  ({                                                                                               \
    uint32_t r_;                                                                                   \
    __asm__ volatile(insn " %0, %1" : "=r"(r_) : "f"(fl(a)));                                      \
    r_;                                                                                            \
  })
#define T(n, expr, expect, expect_flags)                                                           \
  do {                                                                                             \
    take_flags();                                                                                  \
    uint32_t got_ = (expr);                                                                        \
    check(n, got_, expect, take_flags(), expect_flags);                                            \
  } while (0)

#define ONE 0x3f800000u
#define HALF_ULP 0x33800000u    /* 2^-24: half an ulp of 1.0 */
#define THREE_Q_ULP 0x33c00000u /* 1.5 * 2^-24 */

static void rounding(void) {
  /* 1 + 2^-24 is a tie between 1 and 1 + 2^-23. */
  T(1, OP2("fadd.s", "rne", ONE, HALF_ULP), ONE, NX);
  T(2, OP2("fadd.s", "rtz", ONE, HALF_ULP), ONE, NX);
  T(3, OP2("fadd.s", "rdn", ONE, HALF_ULP), ONE, NX);
  T(4, OP2("fadd.s", "rup", ONE, HALF_ULP), ONE + 1, NX);
  T(5, OP2("fadd.s", "rmm", ONE, HALF_ULP), ONE + 1, NX);
  T(6, OP2("fadd.s", "rne", ONE | 0x80000000u, HALF_ULP | 0x80000000u), 0xbf800000u, NX);
  T(7, OP2("fadd.s", "rdn", ONE | 0x80000000u, HALF_ULP | 0x80000000u), 0xbf800001u, NX);
  T(8, OP2("fadd.s", "rup", ONE | 0x80000000u, HALF_ULP | 0x80000000u), 0xbf800000u, NX);
  T(9, OP2("fadd.s", "rmm", ONE | 0x80000000u, HALF_ULP | 0x80000000u), 0xbf800001u, NX);
  T(10, OP2("fadd.s", "rne", ONE, THREE_Q_ULP), ONE + 1, NX);
  T(11, OP2("fadd.s", "rtz", ONE, THREE_Q_ULP), ONE, NX);
  T(12, OP2("fadd.s", "rmm", ONE, THREE_Q_ULP), ONE + 1, NX);
  /* RNE ties to even: 1 + 2^-23 + 2^-24 rounds up to 1 + 2^-22. */
  T(13, OP2("fadd.s", "rne", ONE + 1, HALF_ULP), ONE + 2, NX);
  T(14, OP2("fadd.s", "rmm", ONE + 1, HALF_ULP), ONE + 2, NX);
  /* Dynamic rounding mode from frm. */
  __asm__ volatile("csrwi frm, 3"); /* RUP */
  T(15, OP2("fadd.s", "dyn", ONE, HALF_ULP), ONE + 1, NX);
  __asm__ volatile("csrwi frm, 4"); /* RMM */
  T(16, OP2("fmul.s", "dyn", 0x3f800001u, 0x3f800001u), 0x3f800002u, NX);
  __asm__ volatile("csrwi frm, 1"); /* RTZ */
  T(17, OP2("fdiv.s", "dyn", ONE, 0x40400000u), 0x3eaaaaaau, NX);
  __asm__ volatile("csrwi frm, 0");
  T(18, OP2("fdiv.s", "dyn", ONE, 0x40400000u), 0x3eaaaaabu, NX);
  /* fcvt.s.w: 2^24 + 1 is a tie. */
  T(19, FROMINT("fcvt.s.w", "rne", 16777217), 0x4b800000u, NX);
  T(20, FROMINT("fcvt.s.w", "rup", 16777217), 0x4b800001u, NX);
  T(21, FROMINT("fcvt.s.w", "rtz", 16777217), 0x4b800000u, NX);
  T(22, FROMINT("fcvt.s.w", "rmm", 16777217), 0x4b800001u, NX);
  T(23, FROMINT("fcvt.s.w", "rdn", -16777217), 0xcb800001u, NX);
  T(24, FROMINT("fcvt.s.wu", "rne", 0xffffffffu), 0x4f800000u, NX);
  T(25, FROMINT("fcvt.s.wu", "rtz", 0xffffffffu), 0x4f7fffffu, NX);
  T(26, FROMINT("fcvt.s.w", "rne", 0x80000000u), 0xcf000000u, 0);
  /* Overflow result depends on the mode. */
  T(27, OP2("fmul.s", "rne", 0x7f000000u, 0x40000000u), 0x7f800000u, OF | NX);
  T(28, OP2("fmul.s", "rtz", 0x7f000000u, 0x40000000u), 0x7f7fffffu, OF | NX);
  T(29, OP2("fmul.s", "rdn", 0x7f000000u, 0x40000000u), 0x7f7fffffu, OF | NX);
  T(30, OP2("fmul.s", "rdn", 0xff000000u, 0x40000000u), 0xff800000u, OF | NX);
  T(31, OP2("fmul.s", "rmm", 0x7f000000u, 0x40000000u), 0x7f800000u, OF | NX);
  /* Exact cancellation: +0, but -0 when rounding down. */
  T(32, OP2("fsub.s", "rne", ONE, ONE), 0u, 0);
  T(33, OP2("fsub.s", "rdn", ONE, ONE), 0x80000000u, 0);
  T(34, OP2("fsub.s", "rmm", ONE, ONE), 0u, 0);
}

static void flags_and_nans(void) {
  T(40, OP2("fdiv.s", "rne", 0, 0), QNAN, NV);
  T(41, OP2("fsub.s", "rne", 0x7f800000u, 0x7f800000u), QNAN, NV);
  T(42, OP2("fadd.s", "rne", 0x7fc12345u, ONE), QNAN, 0);  /* qNaN: canonical, no NV */
  T(43, OP2("fadd.s", "rne", 0x7f800001u, ONE), QNAN, NV); /* sNaN */
  T(44, OP2("fadd.s", "rmm", 0x7f800001u, ONE), QNAN, NV);
  T(45, OP2("fdiv.s", "rne", ONE, 0), 0x7f800000u, DZ);
  T(46, OP2("fdiv.s", "rne", 0x80000000u | ONE, 0), 0xff800000u, DZ);
  /* Underflow: tiny and inexact; an exact subnormal does not underflow. */
  T(47, OP2("fmul.s", "rne", 0x0d800001u, 0x2d800000u), 0x00002000u, UF | NX);
  T(48, OP2("fmul.s", "rne", 0x00000001u, ONE), 0x00000001u, 0);
  T(49, OP2("fmul.s", "rne", 0x00800000u, 0x3f000000u), 0x00400000u, 0);
  /* Tininess is detected after rounding: (2^25-1) * 2^-151 rounds to 2^-126, not tiny. */
  T(50, OP2("fmul.s", "rne", 0x21118e00u, 0x1ee12000u), 0x00800000u, NX);
  T(51, OP2("fmul.s", "rmm", 0x21118e00u, 0x1ee12000u), 0x00800000u, NX);
  T(52, OP2("fmul.s", "rtz", 0x21118e00u, 0x1ee12000u), 0x007fffffu, UF | NX);
  /* Accrual: flags stay set until software clears them. */
  take_flags();
  OP2("fdiv.s", "rne", ONE, 0);
  OP2("fadd.s", "rne", ONE, HALF_ULP);
  check(53, take_flags(), DZ | NX, 0, 0);
  check(54, take_flags(), 0, 0, 0);
  /* fsgnj* never canonicalise and never raise flags. */
  T(55, OP2X("fsgnjn.s", 0x7fc12345u, 0x7fc12345u), 0xffc12345u, 0);
  T(56, OP2X("fsgnjx.s", 0x80000001u, 0x80000000u), 0x00000001u, 0);
  T(57, OP2X("fsgnj.s", 0x7f800001u, 0x80000000u), 0xff800001u, 0);
  /* Comparisons: feq is quiet, flt/fle signal on any NaN. */
  T(58, CMP("feq.s", QNAN, ONE), 0, 0);
  T(59, CMP("feq.s", 0x7f800001u, ONE), 0, NV);
  T(60, CMP("flt.s", QNAN, ONE), 0, NV);
  T(61, CMP("fle.s", ONE, QNAN), 0, NV);
  T(62, CMP("feq.s", 0x80000000u, 0), 1, 0);
  T(63, CMP("flt.s", 0x80000000u, 0), 0, 0);
  T(64, CMP("fle.s", 0x80000000u, 0), 1, 0);
  T(65, CMP("flt.s", 0xbf800000u, ONE), 1, 0);
  /* fmin/fmax (2.2): NaN operands, -0 < +0. */
  T(66, OP2X("fmin.s", QNAN, ONE), ONE, 0);
  T(67, OP2X("fmax.s", ONE, 0x7f800001u), ONE, NV);
  T(68, OP2X("fmin.s", QNAN, 0x7fc12345u), QNAN, 0);
  T(69, OP2X("fmin.s", 0x80000000u, 0), 0x80000000u, 0);
  T(70, OP2X("fmax.s", 0x80000000u, 0), 0u, 0);
  T(71, OP2X("fmax.s", 0xbf800000u, 0x40000000u), 0x40000000u, 0);
  T(72, OP2X("fmin.s", 0xbf800000u, 0x40000000u), 0xbf800000u, 0);
  /* fclass: one bit per class. */
  T(73, UNARY_X("fclass.s", 0xff800000u), 1u << 0, 0);
  T(74, UNARY_X("fclass.s", 0xbf800000u), 1u << 1, 0);
  T(75, UNARY_X("fclass.s", 0x80000001u), 1u << 2, 0);
  T(76, UNARY_X("fclass.s", 0x80000000u), 1u << 3, 0);
  T(77, UNARY_X("fclass.s", 0x00000000u), 1u << 4, 0);
  T(78, UNARY_X("fclass.s", 0x00000001u), 1u << 5, 0);
  T(79, UNARY_X("fclass.s", ONE), 1u << 6, 0);
  T(80, UNARY_X("fclass.s", 0x7f800000u), 1u << 7, 0);
  T(81, UNARY_X("fclass.s", 0x7f800001u), 1u << 8, 0);
  T(82, UNARY_X("fclass.s", QNAN), 1u << 9, 0);
  /* fmv moves bits unchanged (no canonicalisation). */
  T(83, UNARY_X("fmv.x.w", 0x7f800001u), 0x7f800001u, 0);
}

static void conversions(void) {
  T(90, TOINT("fcvt.w.s", "rtz", 0x4f32d05eu), 0x7fffffffu, NV); /* 3e9 */
  T(91, TOINT("fcvt.w.s", "rtz", 0xcf32d05eu), 0x80000000u, NV); /* -3e9 */
  T(92, TOINT("fcvt.w.s", "rtz", QNAN), 0x7fffffffu, NV);
  T(93, TOINT("fcvt.w.s", "rtz", 0xff800000u), 0x80000000u, NV);
  T(94, TOINT("fcvt.w.s", "rtz", 0x7f800000u), 0x7fffffffu, NV);
  T(95, TOINT("fcvt.w.s", "rtz", 0xcf000000u), 0x80000000u, 0);    /* -2^31 exactly */
  T(96, TOINT("fcvt.w.s", "rtz", 0x4f000000u), 0x7fffffffu, NV);   /* 2^31 */
  T(97, TOINT("fcvt.wu.s", "rtz", 0xbf800000u), 0, NV);            /* -1 */
  T(98, TOINT("fcvt.wu.s", "rtz", 0xbf000000u), 0, NX);            /* -0.5 rounds to 0 */
  T(99, TOINT("fcvt.wu.s", "rdn", 0xbf000000u), 0, NV);            /* -0.5 rounds to -1 */
  T(100, TOINT("fcvt.wu.s", "rtz", 0x4fa00000u), 0xffffffffu, NV); /* 5.4e9 */
  T(101, TOINT("fcvt.wu.s", "rtz", QNAN), 0xffffffffu, NV);
  T(102, TOINT("fcvt.wu.s", "rtz", 0x4f7fffffu), 0xffffff00u, 0);
  /* 2.5 and -2.5 in every mode. */
  T(103, TOINT("fcvt.w.s", "rne", 0x40200000u), 2, NX);
  T(104, TOINT("fcvt.w.s", "rtz", 0x40200000u), 2, NX);
  T(105, TOINT("fcvt.w.s", "rdn", 0x40200000u), 2, NX);
  T(106, TOINT("fcvt.w.s", "rup", 0x40200000u), 3, NX);
  T(107, TOINT("fcvt.w.s", "rmm", 0x40200000u), 3, NX);
  T(108, TOINT("fcvt.w.s", "rne", 0xc0200000u), (uint32_t)-2, NX);
  T(109, TOINT("fcvt.w.s", "rdn", 0xc0200000u), (uint32_t)-3, NX);
  T(110, TOINT("fcvt.w.s", "rup", 0xc0200000u), (uint32_t)-2, NX);
  T(111, TOINT("fcvt.w.s", "rmm", 0xc0200000u), (uint32_t)-3, NX);
  T(112, TOINT("fcvt.w.s", "rne", 0x3fc00000u), 2, NX); /* 1.5 */
  T(113, TOINT("fcvt.w.s", "rne", 0x00000001u), 0, NX); /* subnormal */
  T(114, TOINT("fcvt.w.s", "rup", 0x00000001u), 1, NX);
  T(115, TOINT("fcvt.w.s", "rne", 0x42280000u), 42, 0);
}

static void sqrt_and_fma(void) {
  float r;
  take_flags();
  __asm__ volatile("fsqrt.s %0, %1" : "=f"(r) : "f"(4.0f));
  check(120, bits(r), 0x40000000u, take_flags(), 0);
  __asm__ volatile("fsqrt.s %0, %1" : "=f"(r) : "f"(2.0f));
  check(121, bits(r), 0x3fb504f3u, take_flags(), NX);
  __asm__ volatile("fsqrt.s %0, %1, rup" : "=f"(r) : "f"(2.0f));
  check(122, bits(r), 0x3fb504f4u, take_flags(), NX);
  __asm__ volatile("fsqrt.s %0, %1" : "=f"(r) : "f"(fl(0xbf800000u)));
  check(123, bits(r), QNAN, take_flags(), NV);
  __asm__ volatile("fsqrt.s %0, %1" : "=f"(r) : "f"(fl(0x80000000u)));
  check(124, bits(r), 0x80000000u, take_flags(), 0);
  /* (1 + 2^-12)^2 - 1 = 2^-11 + 2^-24 exactly with one rounding; 2^-11 with two. */
  T(125, OP3("fmadd.s", "rne", 0x3f800800u, 0x3f800800u, 0xbf800000u), 0x3a000400u, 0);
  T(126, OP3("fmsub.s", "rne", 0x40000000u, 0x40400000u, ONE), 0x40a00000u, 0);  /* 6-1 */
  T(127, OP3("fnmsub.s", "rne", 0x40000000u, 0x40400000u, ONE), 0xc0a00000u, 0); /* -6+1 */
  T(128, OP3("fnmadd.s", "rne", 0x40000000u, 0x40400000u, ONE), 0xc0e00000u, 0); /* -6-1 */
  T(129, OP3("fmadd.s", "rne", 0x7f800000u, 0, QNAN), QNAN, NV);
  T(130, OP3("fmadd.s", "rmm", 0x7f800000u, 0, QNAN), QNAN, NV);
  T(131, OP3("fmadd.s", "rne", ONE, ONE, 0x7f800001u), QNAN, NV);
  T(132, OP3("fmadd.s", "rtz", 0x3f800800u, 0x3f800800u, 0x33000000u), 0x3f801000u, NX);
  T(133, OP3("fmadd.s", "rup", 0x3f800800u, 0x3f800800u, 0x33000000u), 0x3f801001u, NX);
  T(134, OP3("fmadd.s", "rmm", 0x3f800800u, 0x3f800800u, 0), 0x3f801001u, NX);
  T(135, OP3("fmadd.s", "rmm", 0x3f800800u, 0x3f800800u, 0x33000000u), 0x3f801001u, NX);
  T(136, OP3("fmadd.s", "rne", 0x3f800800u, 0x3f800800u, 0), 0x3f801000u, NX);
}

int main(void) {
  rounding();
  flags_and_nans();
  conversions();
  sqrt_and_fma();
  return failed;
}
