#pragma once
/// Instruction semantics: exec() runs one predecoded instruction on one hart's (or lane's)
/// architectural state. It reads s.pc, never writes it, and returns the next pc or the trap
/// to take. exec_each() is the same semantics with the lane loop inside each operation: a
/// SIMT warp dispatches once per warp instruction and runs the body on every active lane.

#include "models/cpu/csr.h"
#include "models/cpu/fpu.h"
#include "models/cpu/hart_state.h"
#include "models/cpu/isa.h"
#include "models/cpu/memory_if.h"

#include <cstdint>
#include <type_traits>

namespace cpu {

enum class Event : uint8_t {
  NONE,
  TRAP,      ///< take exception `cause` with `tval`; next_pc is the faulting pc
  WFI,       ///< wait for an interrupt, then continue at next_pc
  CSR_WRITE, ///< interrupt enables or pending bits may have changed: check interrupts
  SYNC,      ///< a memory access asked to leave the fast loop (MMIO, tohost)
  ACCEL,     ///< custom-0 instruction for an attached accelerator; the caller executes it
};

struct ExecResult {
  uint32_t next_pc;
  Event event;
  Exception cause;
  uint32_t tval;
};

namespace detail {
inline ExecResult trap(uint32_t pc, Exception cause, uint32_t tval) {
  return {pc, Event::TRAP, cause, tval};
}
inline int32_t sx(uint32_t v) {
  return static_cast<int32_t>(v);
}
} // namespace detail

/// Whether the conditional branch OP (BEQ ... BGEU) is taken on source values `a` and `b`: the
/// one definition of the conditions, for exec_each() and for warps that branch on a lane mask.
template <Op OP>
__attribute__((always_inline)) inline bool branch_taken(uint32_t a, uint32_t b) {
  using detail::sx;
  if constexpr (OP == Op::BEQ)
    return a == b;
  else if constexpr (OP == Op::BNE)
    return a != b;
  else if constexpr (OP == Op::BLT)
    return sx(a) < sx(b);
  else if constexpr (OP == Op::BGE)
    return sx(a) >= sx(b);
  else if constexpr (OP == Op::BLTU)
    return a < b;
  else {
    static_assert(OP == Op::BGEU, "not a conditional branch");
    return a >= b;
  }
}

/// Calls f(std::integral_constant<Op, OP>{}) when `op` is a conditional branch OP and returns
/// true; false (f not called) for any other operation.
template <typename F>
__attribute__((always_inline)) inline bool with_branch_op(Op op, F&& f) {
  switch (op) {
  case Op::BEQ:
    return f(std::integral_constant<Op, Op::BEQ>{}), true;
  case Op::BNE:
    return f(std::integral_constant<Op, Op::BNE>{}), true;
  case Op::BLT:
    return f(std::integral_constant<Op, Op::BLT>{}), true;
  case Op::BGE:
    return f(std::integral_constant<Op, Op::BGE>{}), true;
  case Op::BLTU:
    return f(std::integral_constant<Op, Op::BLTU>{}), true;
  case Op::BGEU:
    return f(std::integral_constant<Op, Op::BGEU>{}), true;
  default:
    return false;
  }
}

#define GRUG_LOAD(T, EXT)                                                                          \
  do {                                                                                             \
    const uint32_t a = x[d.rs1] + static_cast<uint32_t>(d.imm);                                    \
    if (a & (sizeof(T) - 1))                                                                       \
      return detail::trap(pc, Exception::LOAD_MISALIGNED, a);                                      \
    T v;                                                                                           \
    const MemStatus st = mem.load(a, v);                                                           \
    if (st != MemStatus::OK) {                                                                     \
      if (st == MemStatus::FAULT)                                                                  \
        return detail::trap(pc, Exception::LOAD_ACCESS, a);                                        \
      ev = Event::SYNC;                                                                            \
    }                                                                                              \
    x[d.rd] = static_cast<uint32_t>(static_cast<int32_t>(static_cast<EXT>(v))); /* sign/zero */    \
  } while (0)

#define GRUG_STORE(T, VALUE)                                                                       \
  do {                                                                                             \
    const uint32_t a = x[d.rs1] + static_cast<uint32_t>(d.imm);                                    \
    if (a & (sizeof(T) - 1))                                                                       \
      return detail::trap(pc, Exception::STORE_MISALIGNED, a);                                     \
    const MemStatus st = mem.store(a, static_cast<T>(VALUE));                                      \
    if (st != MemStatus::OK) {                                                                     \
      if (st == MemStatus::FAULT)                                                                  \
        return detail::trap(pc, Exception::STORE_ACCESS, a);                                       \
      ev = Event::SYNC;                                                                            \
    }                                                                                              \
  } while (0)

/// The outcome selects the next pc without a host branch (lanes of a warp disagree).
#define GRUG_BRANCH(COND)                                                                          \
  do {                                                                                             \
    npc = (COND) ? pc + static_cast<uint32_t>(d.imm) : npc;                                        \
    if (npc & 2)                                                                                   \
      return detail::trap(pc, Exception::INSN_MISALIGNED, npc);                                    \
  } while (0)

/// FP instructions are illegal while mstatus.FS is Off; those that write FP state set Dirty.
/// In a body whose caller knows that the hart's FS is Dirty (FS_KNOWN) there is nothing to check
/// or set.
#define GRUG_FS_CHECK()                                                                            \
  do {                                                                                             \
    if constexpr (!FS_KNOWN)                                                                       \
      if (!(s.mstatus & mstatus::FS))                                                              \
        return detail::trap(pc, Exception::ILLEGAL_INSN, d.raw);                                   \
  } while (0)
#define GRUG_FS_DIRTY()                                                                            \
  do {                                                                                             \
    if constexpr (!FS_KNOWN)                                                                       \
      s.mstatus |= mstatus::FS_DIRTY;                                                              \
  } while (0)
#define GRUG_FP_ON()                                                                               \
  do {                                                                                             \
    GRUG_FS_CHECK();                                                                               \
    GRUG_FS_DIRTY();                                                                               \
  } while (0)

/// Effective rounding mode; reserved static or dynamic modes are illegal.
#define GRUG_FP_RM(rm)                                                                             \
  const unsigned rm = d.rm == fp::DYN ? s.frm : d.rm;                                              \
  if (rm > fp::RMM)                                                                                \
  return detail::trap(pc, Exception::ILLEGAL_INSN, d.raw)

/// GRUG_FP_ON and GRUG_FP_RM in a GRUG_LANE_FP body: the caller of the inexact variant has
/// established that FS is Dirty and the rounding mode RNE (nothing to check or set).
#define GRUG_FP_HOST_RM(RM)                                                                        \
  unsigned RM = fp::RNE;                                                                           \
  if constexpr (EXACT) {                                                                           \
    GRUG_FP_ON();                                                                                  \
    RM = d.rm == fp::DYN ? s.frm : d.rm;                                                           \
    if (RM > fp::RMM)                                                                              \
      return detail::trap(pc, Exception::ILLEGAL_INSN, d.raw);                                     \
  }

#define GRUG_FP_ARITH(KIND, RNE_EXPR)                                                              \
  do {                                                                                             \
    GRUG_FP_HOST_RM(rm);                                                                           \
    const uint32_t ab = f[d.rs1], bb = f[d.rs2];                                                   \
    if (rm == fp::RNE) {                                                                           \
      f[d.rd] = fp::rne<EXACT>(s, ab, bb, [](float fa, float fb) { return RNE_EXPR; });            \
    } else {                                                                                       \
      f[d.rd] = fp::arith_rounded(fp::Arith::KIND, ab, bb, 0, rm, s.fflags);                       \
    }                                                                                              \
  } while (0)

#define GRUG_FP_FMA(KIND, NEG_PRODUCT, NEG_ADDEND)                                                 \
  do {                                                                                             \
    GRUG_FP_HOST_RM(rm);                                                                           \
    const uint32_t ab = f[d.rs1], bb = f[d.rs2], cb = f[d.rs3];                                    \
    if (rm == fp::RNE)                                                                             \
      f[d.rd] = fp::fma_rne<EXACT>(s, ab ^ (NEG_PRODUCT ? 0x80000000u : 0), bb,                    \
                                   cb ^ (NEG_ADDEND ? 0x80000000u : 0));                           \
    else                                                                                           \
      f[d.rd] = fp::arith_rounded(fp::Arith::KIND, ab, bb, cb, rm, s.fflags);                      \
  } while (0)

// clang-format off
/// The body of a lane: the lane's state `s` (registers x, f) and memory `mem`; it may set `npc`
/// and `ev` or return a trap. FS_KNOWN: the caller knows the hart's FS is Dirty.
#define GRUG_LANE_BODY(FS_KNOWN_VALUE, ...)                                                        \
  constexpr bool FS_KNOWN = FS_KNOWN_VALUE;                                                        \
  (void)FS_KNOWN;                                                                                  \
  uint32_t npc = pc + 4;                                                                           \
  Event ev = Event::NONE;                                                                          \
  auto& x = s.x;                                                                                   \
  auto& f = s.f;                                                                                   \
  (void)mem;                                                                                       \
  (void)x;                                                                                         \
  (void)f;                                                                                         \
  __VA_ARGS__                                                                                      \
  return {npc, ev, Exception::INSN_MISALIGNED, 0};

/// One lane's execution of the instruction being dispatched (GRUG_LANE_BODY).
#define GRUG_LANE(...)                                                                             \
  return each([&](HartState& s, auto& mem) __attribute__((always_inline)) -> ExecResult {          \
    GRUG_LANE_BODY(false, __VA_ARGS__)                                                             \
  })

/// The lane body of an RNE-capable F operation on the host FPU whose only effects are f[d.rd],
/// fflags and mstatus.FS: `each.host_fp(body)` runs `body(s, mem, exact)`, where `exact` is
/// std::true_type (flags accrued per operation) or std::false_type (host flags left to the
/// caller, allowed only when the lane's FS is Dirty and it rounds RNE: nothing is checked).
#define GRUG_LANE_FP(...)                                                                          \
  return each.host_fp([&](HartState& s, auto& mem, auto exact) __attribute__((always_inline))     \
                          -> ExecResult {                                                          \
    constexpr bool EXACT = decltype(exact)::value;                                                 \
    constexpr bool FS_KNOWN = false;                                                               \
    (void)FS_KNOWN;                                                                                \
    (void)exact;                                                                                   \
    auto& x = s.x;                                                                                 \
    auto& f = s.f;                                                                                 \
    (void)mem;                                                                                     \
    (void)x;                                                                                       \
    __VA_ARGS__                                                                                    \
    return {pc + 4, Event::NONE, Exception::INSN_MISALIGNED, 0};                                   \
  })

/// The lane body of an F instruction that needs FS on and whose other effects are its own:
/// `each.fs_on(body)` runs `body(s, mem, known)`, where `known` is std::true_type when the
/// caller knows the hart's FS is Dirty (GRUG_FS_CHECK and GRUG_FS_DIRTY do nothing) and
/// std::false_type otherwise.
#define GRUG_LANE_FS(...)                                                                          \
  return each.fs_on([&](HartState& s, auto& mem, auto known) __attribute__((always_inline))       \
                        -> ExecResult {                                                            \
    (void)known;                                                                                   \
    GRUG_LANE_BODY(decltype(known)::value, __VA_ARGS__)                                            \
  })
// clang-format on

/// The semantics of every instruction, written once: dispatches on `d` (at `pc`) once and hands
/// the lane body to `each`, which runs it as `f(HartState&, Mem&) -> ExecResult` on every hart
/// that executes `d` -- one hart (exec() below), or the active lanes of a warp -- and returns
/// the result its caller wants; the F operations that round on the host FPU go to
/// `each.host_fp(f)` instead (GRUG_LANE_FP). Bodies never write s.pc.
template <typename Each>
__attribute__((always_inline)) inline ExecResult exec_each(const Decoded& decoded, uint32_t pc,
                                                           Each&& each) {
  // A local copy: the lane bodies' register stores cannot alias it, so its fields stay in host
  // registers across the lanes (stores through uint32_t* may alias the original's fields).
  const Decoded d = decoded;
  const uint32_t imm = static_cast<uint32_t>(d.imm);
  using detail::sx;

  // One GRUG_LANE body per operation, laid out like statements.
  // clang-format off
  switch (d.op) {
  // RV32I
  case Op::LUI:
    GRUG_LANE(
      x[d.rd] = imm;
    );
  case Op::AUIPC:
    GRUG_LANE(
      x[d.rd] = pc + imm;
    );
  case Op::JAL:
    GRUG_LANE(
      npc = pc + imm;
      if (npc & 2)
        return detail::trap(pc, Exception::INSN_MISALIGNED, npc);
      x[d.rd] = pc + 4;
    );
  case Op::JALR:
    GRUG_LANE(
      npc = (x[d.rs1] + imm) & ~1u;
      if (npc & 2)
        return detail::trap(pc, Exception::INSN_MISALIGNED, npc);
      x[d.rd] = pc + 4;
    );
  case Op::BEQ:
    GRUG_LANE(
      GRUG_BRANCH(branch_taken<Op::BEQ>(x[d.rs1], x[d.rs2]));
    );
  case Op::BNE:
    GRUG_LANE(
      GRUG_BRANCH(branch_taken<Op::BNE>(x[d.rs1], x[d.rs2]));
    );
  case Op::BLT:
    GRUG_LANE(
      GRUG_BRANCH(branch_taken<Op::BLT>(x[d.rs1], x[d.rs2]));
    );
  case Op::BGE:
    GRUG_LANE(
      GRUG_BRANCH(branch_taken<Op::BGE>(x[d.rs1], x[d.rs2]));
    );
  case Op::BLTU:
    GRUG_LANE(
      GRUG_BRANCH(branch_taken<Op::BLTU>(x[d.rs1], x[d.rs2]));
    );
  case Op::BGEU:
    GRUG_LANE(
      GRUG_BRANCH(branch_taken<Op::BGEU>(x[d.rs1], x[d.rs2]));
    );
  case Op::LB:
    GRUG_LANE(
      GRUG_LOAD(uint8_t, int8_t);
    );
  case Op::LH:
    GRUG_LANE(
      GRUG_LOAD(uint16_t, int16_t);
    );
  case Op::LW:
    GRUG_LANE(
      GRUG_LOAD(uint32_t, uint32_t);
    );
  case Op::LBU:
    GRUG_LANE(
      GRUG_LOAD(uint8_t, uint8_t);
    );
  case Op::LHU:
    GRUG_LANE(
      GRUG_LOAD(uint16_t, uint16_t);
    );
  case Op::SB:
    GRUG_LANE(
      GRUG_STORE(uint8_t, x[d.rs2]);
    );
  case Op::SH:
    GRUG_LANE(
      GRUG_STORE(uint16_t, x[d.rs2]);
    );
  case Op::SW:
    GRUG_LANE(
      GRUG_STORE(uint32_t, x[d.rs2]);
    );
  case Op::ADDI:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] + imm;
    );
  case Op::SLTI:
    GRUG_LANE(
      x[d.rd] = sx(x[d.rs1]) < d.imm;
    );
  case Op::SLTIU:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] < imm;
    );
  case Op::XORI:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] ^ imm;
    );
  case Op::ORI:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] | imm;
    );
  case Op::ANDI:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] & imm;
    );
  case Op::SLLI:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] << d.rs2;
    );
  case Op::SRLI:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] >> d.rs2;
    );
  case Op::SRAI:
    GRUG_LANE(
      x[d.rd] = static_cast<uint32_t>(sx(x[d.rs1]) >> d.rs2);
    );
  case Op::ADD:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] + x[d.rs2];
    );
  case Op::SUB:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] - x[d.rs2];
    );
  case Op::SLL:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] << (x[d.rs2] & 31);
    );
  case Op::SLT:
    GRUG_LANE(
      x[d.rd] = sx(x[d.rs1]) < sx(x[d.rs2]);
    );
  case Op::SLTU:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] < x[d.rs2];
    );
  case Op::XOR:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] ^ x[d.rs2];
    );
  case Op::SRL:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] >> (x[d.rs2] & 31);
    );
  case Op::SRA:
    GRUG_LANE(
      x[d.rd] = static_cast<uint32_t>(sx(x[d.rs1]) >> (x[d.rs2] & 31));
    );
  case Op::OR:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] | x[d.rs2];
    );
  case Op::AND:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] & x[d.rs2];
    );
  case Op::FENCE:
    GRUG_LANE(
    );
  case Op::FENCE_I: // the predecode cache is kept coherent on every store
    GRUG_LANE(
    );
  case Op::ECALL:
    GRUG_LANE(
      return detail::trap(pc, Exception::ECALL_M, 0);
    );
  case Op::EBREAK:
    GRUG_LANE(
      return detail::trap(pc, Exception::BREAKPOINT, pc);
    );
  case Op::MRET:
    GRUG_LANE(
      npc = s.mepc;
      s.mstatus = (s.mstatus & ~mstatus::MIE) | ((s.mstatus & mstatus::MPIE) ? mstatus::MIE : 0) |
                  mstatus::MPIE;
      s.in_trap = false;
      ev = Event::CSR_WRITE;
    );
  case Op::WFI:
    GRUG_LANE(
      ev = Event::WFI;
    );
  case Op::CSRRW:
  case Op::CSRRS:
  case Op::CSRRC:
  case Op::CSRRWI:
  case Op::CSRRSI:
  case Op::CSRRCI:
    GRUG_LANE(
      uint32_t old;
      if (!csr_instruction(s, d, old))
        return detail::trap(pc, Exception::ILLEGAL_INSN, d.raw);
      x[d.rd] = old;
      ev = Event::CSR_WRITE;
    );
  // M
  case Op::MUL:
    GRUG_LANE(
      x[d.rd] = x[d.rs1] * x[d.rs2];
    );
  case Op::MULH:
    GRUG_LANE(
      x[d.rd] = static_cast<uint32_t>((int64_t{sx(x[d.rs1])} * int64_t{sx(x[d.rs2])}) >> 32);
    );
  case Op::MULHSU:
    GRUG_LANE(
      x[d.rd] = static_cast<uint32_t>((int64_t{sx(x[d.rs1])} * int64_t{x[d.rs2]}) >> 32);
    );
  case Op::MULHU:
    GRUG_LANE(
      x[d.rd] = static_cast<uint32_t>((uint64_t{x[d.rs1]} * x[d.rs2]) >> 32);
    );
  case Op::DIV:
    GRUG_LANE(
      const int32_t a = sx(x[d.rs1]), b = sx(x[d.rs2]);
      x[d.rd] = b == 0                        ? ~0u
                : (a == INT32_MIN && b == -1) ? static_cast<uint32_t>(a)
                                              : static_cast<uint32_t>(a / b);
    );
  case Op::DIVU:
    GRUG_LANE(
      x[d.rd] = x[d.rs2] == 0 ? ~0u : x[d.rs1] / x[d.rs2];
    );
  case Op::REM:
    GRUG_LANE(
      const int32_t a = sx(x[d.rs1]), b = sx(x[d.rs2]);
      x[d.rd] = b == 0                        ? static_cast<uint32_t>(a)
                : (a == INT32_MIN && b == -1) ? 0u
                                              : static_cast<uint32_t>(a % b);
    );
  case Op::REMU:
    GRUG_LANE(
      x[d.rd] = x[d.rs2] == 0 ? x[d.rs1] : x[d.rs1] % x[d.rs2];
    );
  // F
  case Op::FLW:
    GRUG_LANE_FS(
      GRUG_FS_CHECK();
      const uint32_t a = x[d.rs1] + imm;
      if (a & 3)
        return detail::trap(pc, Exception::LOAD_MISALIGNED, a);
      uint32_t v;
      const MemStatus st = mem.load(a, v);
      if (st != MemStatus::OK) {
        if (st == MemStatus::FAULT)
          return detail::trap(pc, Exception::LOAD_ACCESS, a);
        ev = Event::SYNC;
      }
      GRUG_FS_DIRTY();
      f[d.rd] = v;
    );
  case Op::FSW:
    GRUG_LANE_FS(
      GRUG_FS_CHECK();
      GRUG_STORE(uint32_t, f[d.rs2]);
    );
  case Op::FMADD_S:
    GRUG_LANE_FP(
      GRUG_FP_FMA(MADD, false, false);
    );
  case Op::FMSUB_S:
    GRUG_LANE_FP(
      GRUG_FP_FMA(MSUB, false, true);
    );
  case Op::FNMSUB_S:
    GRUG_LANE_FP(
      GRUG_FP_FMA(NMSUB, true, false);
    );
  case Op::FNMADD_S:
    GRUG_LANE_FP(
      GRUG_FP_FMA(NMADD, true, true);
    );
  case Op::FADD_S:
    GRUG_LANE_FP(
      GRUG_FP_ARITH(ADD, fa + fb);
    );
  case Op::FSUB_S:
    GRUG_LANE_FP(
      GRUG_FP_ARITH(SUB, fa - fb);
    );
  case Op::FMUL_S:
    GRUG_LANE_FP(
      GRUG_FP_ARITH(MUL, fa * fb);
    );
  case Op::FDIV_S:
    GRUG_LANE_FP(
      GRUG_FP_ARITH(DIV, fa / fb);
    );
  case Op::FSQRT_S:
    GRUG_LANE_FP(
      GRUG_FP_ARITH(SQRT, ((void)fb, fp::host_sqrt(fa)));
    );
  case Op::FSGNJ_S:
    GRUG_LANE_FS(
      GRUG_FP_ON();
      f[d.rd] = (f[d.rs1] & 0x7fffffffu) | (f[d.rs2] & 0x80000000u);
    );
  case Op::FSGNJN_S:
    GRUG_LANE_FS(
      GRUG_FP_ON();
      f[d.rd] = (f[d.rs1] & 0x7fffffffu) | (~f[d.rs2] & 0x80000000u);
    );
  case Op::FSGNJX_S:
    GRUG_LANE_FS(
      GRUG_FP_ON();
      f[d.rd] = f[d.rs1] ^ (f[d.rs2] & 0x80000000u);
    );
  case Op::FMIN_S:
    GRUG_LANE_FS(
      GRUG_FP_ON();
      f[d.rd] = fp::fminmax(f[d.rs1], f[d.rs2], false, s.fflags);
    );
  case Op::FMAX_S:
    GRUG_LANE_FS(
      GRUG_FP_ON();
      f[d.rd] = fp::fminmax(f[d.rs1], f[d.rs2], true, s.fflags);
    );
  case Op::FCVT_W_S:
  case Op::FCVT_WU_S:
    GRUG_LANE_FS(
      GRUG_FP_ON();
      GRUG_FP_RM(rm);
      x[d.rd] = fp::to_int(f[d.rs1], rm, d.op == Op::FCVT_WU_S, s.fflags);
    );
  case Op::FMV_X_W:
    GRUG_LANE_FS(
      GRUG_FS_CHECK();
      x[d.rd] = f[d.rs1];
    );
  case Op::FEQ_S:
    GRUG_LANE_FS(
      GRUG_FP_ON();
      x[d.rd] = fp::feq(f[d.rs1], f[d.rs2], s.fflags);
    );
  case Op::FLT_S:
    GRUG_LANE_FS(
      GRUG_FP_ON();
      x[d.rd] = fp::flt(f[d.rs1], f[d.rs2], s.fflags);
    );
  case Op::FLE_S:
    GRUG_LANE_FS(
      GRUG_FP_ON();
      x[d.rd] = fp::fle(f[d.rs1], f[d.rs2], s.fflags);
    );
  case Op::FCLASS_S:
    GRUG_LANE_FS(
      GRUG_FS_CHECK();
      x[d.rd] = fp::fclass(f[d.rs1]);
    );
  case Op::FCVT_S_W:
  case Op::FCVT_S_WU:
    GRUG_LANE_FP(
      GRUG_FP_HOST_RM(rm);
      const uint32_t v = x[d.rs1];
      if (rm == fp::RNE) {
        if (d.op == Op::FCVT_S_W)
          f[d.rd] = fp::rne_from_int<EXACT>(s, sx(v));
        else
          f[d.rd] = fp::rne_from_int<EXACT>(s, v);
      } else {
        f[d.rd] = fp::arith_rounded(d.op == Op::FCVT_S_W ? fp::Arith::CVT_S_W : fp::Arith::CVT_S_WU,
                                    v, 0, 0, rm, s.fflags);
      }
    );
  case Op::FMV_W_X:
    GRUG_LANE_FS(
      GRUG_FP_ON();
      f[d.rd] = x[d.rs1];
    );
  case Op::CUSTOM0:
    GRUG_LANE(
      ev = Event::ACCEL;
    );
  case Op::ILLEGAL:
  case Op::COUNT:
  default:
    GRUG_LANE(
      if (d.flags & DECODED_FETCH_FAULT)
        return detail::trap(pc, Exception::INSN_ACCESS, pc);
      return detail::trap(pc, Exception::ILLEGAL_INSN, d.raw);
    );
  }
  // clang-format on
}

/// Executes `d` at s.pc on `s`. Never writes s.pc; the caller commits next_pc (or takes
/// the trap) and counts the instruction as retired unless it trapped.
namespace detail {
/// exec_each's `each` for one hart: every body runs once, F flags accrued per operation.
template <typename M>
struct OneHart {
  HartState& s;
  M& mem;
  template <typename Body>
  __attribute__((always_inline)) ExecResult operator()(Body&& body) {
    return body(s, mem);
  }
  template <typename Body>
  __attribute__((always_inline)) ExecResult host_fp(Body&& body) {
    return body(s, mem, std::true_type{});
  }
  template <typename Body>
  __attribute__((always_inline)) ExecResult fs_on(Body&& body) {
    return body(s, mem, std::false_type{});
  }
};
} // namespace detail

template <typename M>
__attribute__((always_inline)) inline ExecResult exec(const Decoded& d, HartState& s, M& mem) {
  return exec_each(d, s.pc, detail::OneHart<M>{s, mem});
}

#undef GRUG_LANE
#undef GRUG_LANE_FP
#undef GRUG_LANE_FS
#undef GRUG_LANE_BODY
#undef GRUG_FS_CHECK
#undef GRUG_FS_DIRTY
#undef GRUG_LOAD
#undef GRUG_STORE
#undef GRUG_BRANCH
#undef GRUG_FP_ON
#undef GRUG_FP_RM
#undef GRUG_FP_HOST_RM
#undef GRUG_FP_ARITH
#undef GRUG_FP_FMA

} // namespace cpu
