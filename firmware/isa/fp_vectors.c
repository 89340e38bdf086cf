/* Runs the differential vectors of fp_vectors.h on this hart. Each record is one instruction
   in one asm block: frm and fflags set, the operands moved in by fmv.w.x (bits, no
   conversion), the instruction with its static or DYN rounding mode, fflags and the
   destination read back. The compiler emits no F instruction of its own here. */
#include "fp_vectors.h"

/* The asm prologue and epilogue around one instruction: "m" is the frm value. */
#define FPV_PRE "csrw frm, %[m]\n\tcsrw fflags, zero\n\t"
#define FPV_POST "\n\tcsrr %[f], fflags"

/* insn fd, fs1, fs2[, rm] */
#define FPV_F2(insn, rm)                                                                           \
  __asm__ volatile(FPV_PRE "fmv.w.x ft0, %[a]\n\tfmv.w.x ft1, %[b]\n\t" insn " ft2, ft0, ft1" rm   \
                           "\n\tfmv.x.w %[r], ft2" FPV_POST                                        \
                   : [r] "=&r"(r), [f] "=&r"(f)                                                    \
                   : [a] "r"(a), [b] "r"(b), [m] "r"(m)                                            \
                   : "ft0", "ft1", "ft2")
/* insn fd, fs1, fs2, fs3, rm */
#define FPV_F3(insn, rm)                                                                           \
  __asm__ volatile(FPV_PRE "fmv.w.x ft0, %[a]\n\tfmv.w.x ft1, %[b]\n\tfmv.w.x ft2, %[c]\n\t" insn  \
                           " ft3, ft0, ft1, ft2" rm "\n\tfmv.x.w %[r], ft3" FPV_POST               \
                   : [r] "=&r"(r), [f] "=&r"(f)                                                    \
                   : [a] "r"(a), [b] "r"(b), [c] "r"(c), [m] "r"(m)                                \
                   : "ft0", "ft1", "ft2", "ft3")
/* The one-operand forms read ft3; ft0 and ft1 (the registers their rs2 field names: 0, or 1
   for the unsigned conversions) hold the vector's other operands, which must not matter. */
#define FPV_UNUSED "fmv.w.x ft0, %[b]\n\tfmv.w.x ft1, %[c]\n\t"
/* insn fd, fs1, rm */
#define FPV_F1(insn, rm)                                                                           \
  __asm__ volatile(FPV_PRE FPV_UNUSED "fmv.w.x ft3, %[a]\n\t" insn " ft2, ft3" rm                  \
                                      "\n\tfmv.x.w %[r], ft2" FPV_POST                             \
                   : [r] "=&r"(r), [f] "=&r"(f)                                                    \
                   : [a] "r"(a), [b] "r"(b), [c] "r"(c), [m] "r"(m)                                \
                   : "ft0", "ft1", "ft2", "ft3")
/* insn rd, fs1[, rm] */
#define FPV_TO_X(insn, rm)                                                                         \
  __asm__ volatile(FPV_PRE FPV_UNUSED "fmv.w.x ft3, %[a]\n\t" insn " %[r], ft3" rm FPV_POST        \
                   : [r] "=&r"(r), [f] "=&r"(f)                                                    \
                   : [a] "r"(a), [b] "r"(b), [c] "r"(c), [m] "r"(m)                                \
                   : "ft0", "ft1", "ft3")
/* insn rd, fs1, fs2 */
#define FPV_CMP(insn, rm)                                                                          \
  __asm__ volatile(FPV_PRE "fmv.w.x ft0, %[a]\n\tfmv.w.x ft1, %[b]\n\t" insn                       \
                           " %[r], ft0, ft1" rm FPV_POST                                           \
                   : [r] "=&r"(r), [f] "=&r"(f)                                                    \
                   : [a] "r"(a), [b] "r"(b), [m] "r"(m)                                            \
                   : "ft0", "ft1")
/* insn fd, rs1, rm */
#define FPV_FROM_X(insn, rm)                                                                       \
  __asm__ volatile(FPV_PRE FPV_UNUSED insn " ft2, %[a]" rm "\n\tfmv.x.w %[r], ft2" FPV_POST        \
                   : [r] "=&r"(r), [f] "=&r"(f)                                                    \
                   : [a] "r"(a), [b] "r"(b), [c] "r"(c), [m] "r"(m)                                \
                   : "ft0", "ft1", "ft2")
/* insn rd, rs1, rs2 (M: fflags must stay clear) */
#define FPV_X2(insn, rm)                                                                           \
  __asm__ volatile(FPV_PRE insn " %[r], %[a], %[b]" rm FPV_POST                                    \
                   : [r] "=&r"(r), [f] "=&r"(f)                                                    \
                   : [a] "r"(a), [b] "r"(b), [m] "r"(m))

/* One case per rounding variant of FORM(insn, rm). */
#define FPV_RM_CASES(FORM, insn)                                                                   \
  switch (v) {                                                                                     \
  case 0:                                                                                          \
    FORM(insn, ", rne");                                                                           \
    break;                                                                                         \
  case 1:                                                                                          \
    FORM(insn, ", rtz");                                                                           \
    break;                                                                                         \
  case 2:                                                                                          \
    FORM(insn, ", rdn");                                                                           \
    break;                                                                                         \
  case 3:                                                                                          \
    FORM(insn, ", rup");                                                                           \
    break;                                                                                         \
  case 4:                                                                                          \
    FORM(insn, ", rmm");                                                                           \
    break;                                                                                         \
  default:                                                                                         \
    FORM(insn, ", dyn");                                                                           \
    break;                                                                                         \
  }

static FpvRecord fpv_exec(uint32_t g, uint32_t i) {
  const uint32_t op = fpv_group_op(g), v = fpv_group_variant(g), m = fpv_variant_frm(v);
  const uint32_t a = fpv_operand(op, i, 0), b = fpv_operand(op, i, 1), c = fpv_operand(op, i, 2);
  uint32_t r = 0, f = 0;
  switch (op) {
  case FPV_FADD:
    FPV_RM_CASES(FPV_F2, "fadd.s");
    break;
  case FPV_FSUB:
    FPV_RM_CASES(FPV_F2, "fsub.s");
    break;
  case FPV_FMUL:
    FPV_RM_CASES(FPV_F2, "fmul.s");
    break;
  case FPV_FDIV:
    FPV_RM_CASES(FPV_F2, "fdiv.s");
    break;
  case FPV_FSQRT:
    FPV_RM_CASES(FPV_F1, "fsqrt.s");
    break;
  case FPV_FMADD:
    FPV_RM_CASES(FPV_F3, "fmadd.s");
    break;
  case FPV_FMSUB:
    FPV_RM_CASES(FPV_F3, "fmsub.s");
    break;
  case FPV_FNMSUB:
    FPV_RM_CASES(FPV_F3, "fnmsub.s");
    break;
  case FPV_FNMADD:
    FPV_RM_CASES(FPV_F3, "fnmadd.s");
    break;
  case FPV_FCVT_W_S:
    FPV_RM_CASES(FPV_TO_X, "fcvt.w.s");
    break;
  case FPV_FCVT_WU_S:
    FPV_RM_CASES(FPV_TO_X, "fcvt.wu.s");
    break;
  case FPV_FCVT_S_W:
    FPV_RM_CASES(FPV_FROM_X, "fcvt.s.w");
    break;
  case FPV_FCVT_S_WU:
    FPV_RM_CASES(FPV_FROM_X, "fcvt.s.wu");
    break;
  case FPV_FMIN:
    FPV_F2("fmin.s", "");
    break;
  case FPV_FMAX:
    FPV_F2("fmax.s", "");
    break;
  case FPV_FSGNJ:
    FPV_F2("fsgnj.s", "");
    break;
  case FPV_FSGNJN:
    FPV_F2("fsgnjn.s", "");
    break;
  case FPV_FSGNJX:
    FPV_F2("fsgnjx.s", "");
    break;
  case FPV_FEQ:
    FPV_CMP("feq.s", "");
    break;
  case FPV_FLT:
    FPV_CMP("flt.s", "");
    break;
  case FPV_FLE:
    FPV_CMP("fle.s", "");
    break;
  case FPV_FCLASS:
    FPV_TO_X("fclass.s", "");
    break;
  case FPV_MUL:
    FPV_X2("mul", "");
    break;
  case FPV_MULH:
    FPV_X2("mulh", "");
    break;
  case FPV_MULHSU:
    FPV_X2("mulhsu", "");
    break;
  case FPV_MULHU:
    FPV_X2("mulhu", "");
    break;
  case FPV_DIV:
    FPV_X2("div", "");
    break;
  case FPV_DIVU:
    FPV_X2("divu", "");
    break;
  case FPV_REM:
    FPV_X2("rem", "");
    break;
  case FPV_REMU:
    FPV_X2("remu", "");
    break;
  default:
    r = f = 0xffffffffu; /* not an operation: never equal to a reference record */
    break;
  }
  const FpvRecord rec = {r, f};
  return rec;
}

void fpv_run(uint32_t first, uint32_t stride, FpvRecord* out) {
  for (uint32_t g = 0; g < FPV_GROUPS; ++g)
    for (uint32_t i = first; i < FPV_N; i += stride)
      out[g * FPV_N + i] = fpv_exec(g, i);
  __asm__ volatile("csrwi frm, 0");
}
