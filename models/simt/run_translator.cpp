#include "models/simt/run_translator.h"

#include "firmware/include/simt.h"
#include "models/cpu/fpu.h"
#include "models/simt/global_memory.h"
#include "models/simt/lane_memory.h"
#include "models/simt/run_translator_ops.h"
#include "models/simt/x86_encoder.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#if defined(__x86_64__) && defined(__linux__)
#define GRUG_TRANSLATE 1
#include <sys/mman.h>
#include <unistd.h>
#else
#define GRUG_TRANSLATE 0
#endif

namespace simt {

namespace {

using cpu::Decoded;
using cpu::Op;
using run_ops::F_BASE;
using run_ops::Kind;
using run_ops::kind_of;
using run_ops::Operands;
using run_ops::operands;
using run_ops::REGS;
using run_ops::store_size;

using namespace x86; // registers, conditions, Mem, Encoder

// Register roles in translated code. Everything else a lane needs lives below the stack
// pointer (the red zone: translated code calls nothing).
constexpr Reg LANE_STATE = RBX;   // the lane's HartState
constexpr Reg SEGS = RBP;         // the lane's column of the segment table
constexpr Reg PAGES = R13;        // the DMI pages
constexpr int32_t RZ_SLOT = -8;   // [rsp - 8]: the lane's thread slot
constexpr int32_t RZ_SAVE = -16;  // the lane's save row
constexpr int32_t RZ_LANE = -24;  // the lane index
constexpr int32_t RZ_ARGS = -32;  // RunLanes*
constexpr int32_t RZ_STORE = -40; // the lane's StagedStore
constexpr uint8_t SP_FIELD = 2;   // a word whose rd field is sp
/// Host registers that hold guest x registers across a lane's run (RAX, RCX, RDX: scratch).
constexpr Reg X_HOST[] = {RSI, RDI, R8, R9, R10, R11, R12, R14, R15};
/// xmm0 and xmm15 are scratch; xmm1..14 hold guest f registers.
constexpr unsigned F_HOST_FIRST = 1, F_HOST_COUNT = 14, XMM_SCRATCH2 = 15;

constexpr int32_t x_off(unsigned r) {
  return static_cast<int32_t>(offsetof(cpu::HartState, x) + 4 * r);
}
constexpr int32_t f_off(unsigned r) {
  return static_cast<int32_t>(offsetof(cpu::HartState, f) + 4 * r);
}
Mem rz(int32_t off) {
  return {RSP, off};
}

/// A guest register's home during the run: a host register (GPR or xmm) or its HartState word.
struct Loc {
  bool in_reg;
  unsigned reg; // a Reg (x) or an xmm number (f)
  Mem mem;
};

/// Emits a run's instructions for the lane in LANE_STATE (SEGS and the red zone set by
/// emit_lane_entry()); `bail` collects the jumps to the give-up exit.
class RunEmitter {
public:
  RunEmitter(Encoder& e, const LaneMemory::Layout& layout, std::vector<size_t>& bail)
      : m_enc(e), m_layout(layout), m_bail(bail) {
    std::fill(std::begin(m_host), std::end(m_host), -1);
  }

  /// Gives guest register `g` (0..31 x, F_BASE + n f) host register `host` for the run.
  void assign(int g, int host) { m_host[g] = static_cast<int8_t>(host); }
  Loc loc(int g) const {
    if (m_host[g] >= 0)
      return {true, static_cast<unsigned>(m_host[g]), {}};
    return {false, 0, {LANE_STATE, g >= F_BASE ? f_off(g - F_BASE) : x_off(g)}};
  }
  /// The home of guest register x`r` / f`r`.
  Loc x_reg(unsigned r) const { return loc(static_cast<int>(r)); }
  Loc f_reg(unsigned r) const { return loc(F_BASE + static_cast<int>(r)); }

  // Moves between a scratch GPR and a guest register.
  void get(Reg dst, const Loc& l) {
    if (l.in_reg)
      m_enc.mov_rr32(dst, static_cast<Reg>(l.reg));
    else
      m_enc.load32(dst, l.mem);
  }
  void put(const Loc& l, Reg src) {
    if (l.in_reg)
      m_enc.mov_rr32(static_cast<Reg>(l.reg), src);
    else
      m_enc.store32(l.mem, src);
  }
  /// A guest f register to/from a scratch GPR (its bits).
  void get_f(Reg dst, const Loc& l) {
    if (l.in_reg)
      m_enc.movd_from_xmm(dst, l.reg);
    else
      m_enc.load32(dst, l.mem);
  }
  void put_f(const Loc& l, Reg src) {
    if (l.in_reg)
      m_enc.movd_to_xmm(l.reg, src);
    else
      m_enc.store32(l.mem, src);
  }
  /// A guest f register to/from xmm `x`.
  void get_x(unsigned x, const Loc& l) {
    if (l.in_reg)
      m_enc.movaps(x, l.reg);
    else
      m_enc.movd_load(x, l.mem);
  }
  void put_x(const Loc& l, unsigned x) {
    if (l.in_reg)
      m_enc.movaps(l.reg, x);
    else
      m_enc.movd_store(l.mem, x);
  }
  /// r32 op= guest register (the r32, r/m32 opcode forms: add 03, or 0b, and 23, sub 2b,
  /// xor 33, cmp 3b; imul 0f af).
  void alu(uint8_t opc, Reg dst, const Loc& l) {
    if (l.in_reg)
      m_enc.op_rr(0, false, {opc}, dst, l.reg);
    else
      m_enc.alu_mem(opc, dst, l.mem);
  }
  void ss(uint8_t opc, unsigned x, const Loc& l) {
    if (l.in_reg)
      m_enc.ss_rr(opc, x, l.reg);
    else
      m_enc.ss_mem(opc, x, l.mem);
  }
  void ucomiss(unsigned x, const Loc& l) {
    if (l.in_reg)
      m_enc.ucomiss_rr(x, l.reg);
    else
      m_enc.ucomiss_mem(x, l.mem);
  }

  /// The code of `d` at `pc`, an instruction kind_of() translates; `load_index`: the loads
  /// before it in the run.
  void insn(const Decoded& d, uint32_t pc, unsigned load_index) {
    switch (kind_of(d)) {
    case Kind::INT:
      return integer(d, pc);
    case Kind::LOAD:
    case Kind::FLOAD:
      return load_insn(d, load_index);
    case Kind::FP_HOST:
      return fp_host(d);
    case Kind::FP_OTHER:
      return fp_other(d);
    case Kind::NONE:
      break;
    }
    untranslated();
  }

  /// The run's last instruction, a store of `size` bytes: staged in the lane's StagedStore
  /// (RZ_STORE), or, when the lane cannot stage it (misaligned, stack overflow, no DMI page),
  /// RunLanes::store_refused set and the lane goes on (the interpreter runs the store).
  void store(const Decoded& d, unsigned size) {
    std::vector<size_t> refuse;
    access(d, size, refuse);
    m_enc.load64(RCX, rz(RZ_STORE));
    m_enc.store32({RCX, static_cast<int32_t>(offsetof(StagedStore, paddr))}, RAX);
    m_enc.alu_imm(4, RAX, (1u << GlobalMemory::PAGE_BITS) - 1);
    m_enc.alu_rr(0x01, RDX, RAX, true); // the host address
    m_enc.store64({RCX, static_cast<int32_t>(offsetof(StagedStore, host))}, RDX);
    if (d.op == Op::FSW)
      get_f(RAX, f_reg(d.rs2));
    else
      get(RAX, x_reg(d.rs2));
    m_enc.store32({RCX, static_cast<int32_t>(offsetof(StagedStore, value))}, RAX);
    const size_t done = m_enc.jmp();
    for (size_t at : refuse)
      m_enc.bind(at);
    m_enc.load64(RCX, rz(RZ_ARGS));
    m_enc.store_imm32({RCX, static_cast<int32_t>(offsetof(RunLanes, store_refused))}, 1);
    m_enc.bind(done);
  }

private:
  [[noreturn]] static void untranslated() {
    throw std::logic_error("RunEmitter: an instruction that kind_of() does not translate");
  }

  /// RV32I but control, CSR and system instructions; M through mul_div().
  void integer(const Decoded& d, uint32_t pc) {
    const uint32_t imm = static_cast<uint32_t>(d.imm);
    switch (d.op) {
    case Op::LUI:
    case Op::AUIPC:
      m_enc.mov_imm32(RAX, d.op == Op::LUI ? imm : pc + imm);
      return put(x_reg(d.rd), RAX);
    case Op::ADDI:
      return alu_imm(0, d, imm);
    case Op::XORI:
      return alu_imm(6, d, imm);
    case Op::ORI:
      return alu_imm(1, d, imm);
    case Op::ANDI:
      return alu_imm(4, d, imm);
    case Op::SLTI:
    case Op::SLTIU:
      m_enc.alu_rr(0x31, RCX, RCX); // xor ecx, ecx (before the compare's flags)
      get(RAX, x_reg(d.rs1));
      m_enc.alu_imm(7, RAX, imm);
      m_enc.setcc(d.op == Op::SLTI ? L : B, RCX);
      return put(x_reg(d.rd), RCX);
    case Op::SLLI:
    case Op::SRLI:
    case Op::SRAI:
      get(RAX, x_reg(d.rs1));
      m_enc.shift_imm(d.op == Op::SLLI ? 4 : d.op == Op::SRLI ? 5 : 7, RAX, d.rs2);
      return put(x_reg(d.rd), RAX);
    case Op::ADD:
      return alu3(0x03, d);
    case Op::SUB:
      return alu3(0x2b, d);
    case Op::XOR:
      return alu3(0x33, d);
    case Op::OR:
      return alu3(0x0b, d);
    case Op::AND:
      return alu3(0x23, d);
    case Op::SLL:
    case Op::SRL:
    case Op::SRA:
      // x86 masks a 32-bit shift count to 5 bits, as RV32 does.
      get(RCX, x_reg(d.rs2));
      get(RAX, x_reg(d.rs1));
      m_enc.shift_cl(d.op == Op::SLL ? 4 : d.op == Op::SRL ? 5 : 7, RAX);
      return put(x_reg(d.rd), RAX);
    case Op::SLT:
    case Op::SLTU:
      m_enc.alu_rr(0x31, RCX, RCX);
      get(RAX, x_reg(d.rs1));
      alu(0x3b, RAX, x_reg(d.rs2));
      m_enc.setcc(d.op == Op::SLT ? L : B, RCX);
      return put(x_reg(d.rd), RCX);
    case Op::FENCE:
    case Op::FENCE_I: // (the decode cache is kept coherent on every store)
      return;
    case Op::MUL:
    case Op::MULH:
    case Op::MULHSU:
    case Op::MULHU:
    case Op::DIV:
    case Op::DIVU:
    case Op::REM:
    case Op::REMU:
      return mul_div(d);
    default:
      untranslated();
    }
  }
  void mul_div(const Decoded& d) {
    switch (d.op) {
    case Op::MUL:
      get(RAX, x_reg(d.rs1));
      imul(RAX, x_reg(d.rs2));
      return put(x_reg(d.rd), RAX);
    case Op::MULH:
    case Op::MULHSU:
    case Op::MULHU:
      // The 64-bit product of the sign- or zero-extended operands (|a| <= 2^31, b < 2^32 for
      // MULHSU: it fits), its high word.
      get(RAX, x_reg(d.rs1));
      if (d.op != Op::MULHU)
        m_enc.movsxd_rr(RAX, RAX);
      get(RCX, x_reg(d.rs2));
      if (d.op == Op::MULH)
        m_enc.movsxd_rr(RCX, RCX);
      m_enc.imul_rr64(RAX, RCX);
      m_enc.shift_imm(5, RAX, 32, true);
      return put(x_reg(d.rd), RAX);
    default:
      return div_rem(d);
    }
  }
  /// DIV, DIVU, REM, REMU. A zero divisor or INT32_MIN / -1 gives up (the interpreter has
  /// RISC-V's results).
  void div_rem(const Decoded& d) {
    const bool is_signed = d.op == Op::DIV || d.op == Op::REM;
    get(RCX, x_reg(d.rs2));
    get(RAX, x_reg(d.rs1));
    m_enc.test_rr(RCX, RCX);
    m_bail.push_back(m_enc.jcc(E));
    if (is_signed) {
      m_enc.alu_imm(7, RCX, ~0u);
      const size_t ok = m_enc.jcc(NE);
      m_enc.alu_imm(7, RAX, 0x80000000u);
      m_bail.push_back(m_enc.jcc(E));
      m_enc.bind(ok);
      m_enc.cdq();
    } else {
      m_enc.alu_rr(0x31, RDX, RDX);
    }
    m_enc.div(RCX, is_signed);
    put(x_reg(d.rd), d.op == Op::DIV || d.op == Op::DIVU ? RAX : RDX);
  }

  /// LB, LBU, LH, LHU, LW, FLW.
  void load_insn(const Decoded& d, unsigned load_index) {
    switch (d.op) {
    case Op::LB:
      return load(
          d, load_index, 1, [&](Reg r, const Mem& a) { m_enc.movsx8(r, a); }, false);
    case Op::LBU:
      return load(
          d, load_index, 1, [&](Reg r, const Mem& a) { m_enc.movzx8(r, a); }, false);
    case Op::LH:
      return load(
          d, load_index, 2, [&](Reg r, const Mem& a) { m_enc.movsx16(r, a); }, false);
    case Op::LHU:
      return load(
          d, load_index, 2, [&](Reg r, const Mem& a) { m_enc.movzx16(r, a); }, false);
    case Op::LW:
      return load(
          d, load_index, 4, [&](Reg r, const Mem& a) { m_enc.load32(r, a); }, false);
    case Op::FLW:
      return load(
          d, load_index, 4, [&](Reg r, const Mem& a) { m_enc.load32(r, a); }, true);
    default:
      untranslated();
    }
  }

  /// The F arithmetic rounded on the host FPU.
  void fp_host(const Decoded& d) {
    switch (d.op) {
    case Op::FMADD_S:
      return fp_fma(0xa9, d); // a * b + c
    case Op::FMSUB_S:
      return fp_fma(0xab, d); // a * b - c
    case Op::FNMSUB_S:
      return fp_fma(0xad, d); // -(a * b) + c: x86's vfnmadd
    case Op::FNMADD_S:
      return fp_fma(0xaf, d); // -(a * b) - c: x86's vfnmsub
    case Op::FADD_S:
      return fp_arith(0x58, d);
    case Op::FSUB_S:
      return fp_arith(0x5c, d);
    case Op::FMUL_S:
      return fp_arith(0x59, d);
    case Op::FDIV_S:
      return fp_arith(0x5e, d);
    case Op::FSQRT_S:
      m_enc.xorps(0, 0);
      ss(0x51, 0, f_reg(d.rs1));
      return store_canonical(d.rd);
    case Op::FCVT_S_W:
      m_enc.xorps(0, 0);
      if (x_reg(d.rs1).in_reg)
        m_enc.cvtsi2ss_r32(0, static_cast<Reg>(x_reg(d.rs1).reg));
      else
        m_enc.cvtsi2ss_mem(0, x_reg(d.rs1).mem);
      return put_x(f_reg(d.rd), 0); // (never a NaN)
    case Op::FCVT_S_WU:
      get(RAX, x_reg(d.rs1)); // zero-extended: the 64-bit conversion rounds it once
      m_enc.xorps(0, 0);
      m_enc.cvtsi2ss_r64(0, RAX);
      return put_x(f_reg(d.rd), 0);
    default:
      untranslated();
    }
  }

  /// The F instructions without rounding: sign injection, moves, compares, fmin/fmax.
  void fp_other(const Decoded& d) {
    switch (d.op) {
    case Op::FSGNJ_S:
    case Op::FSGNJN_S:
    case Op::FSGNJX_S:
      get_f(RAX, f_reg(d.rs1));
      get_f(RCX, f_reg(d.rs2));
      if (d.op == Op::FSGNJN_S)
        m_enc.alu_imm(6, RCX, ~0u); // not
      m_enc.alu_imm(4, RCX, 0x80000000u);
      if (d.op != Op::FSGNJX_S)
        m_enc.alu_imm(4, RAX, 0x7fffffffu);
      m_enc.alu_rr(d.op == Op::FSGNJX_S ? 0x31 : 0x09, RAX, RCX);
      return put_f(f_reg(d.rd), RAX);
    case Op::FMV_X_W:
      get_f(RAX, f_reg(d.rs1));
      return put(x_reg(d.rd), RAX);
    case Op::FMV_W_X:
      get(RAX, x_reg(d.rs1));
      return put_f(f_reg(d.rd), RAX);
    case Op::FEQ_S:
    case Op::FLT_S:
    case Op::FLE_S:
      return fp_compare(d);
    case Op::FMIN_S:
    case Op::FMAX_S:
      return fp_min_max(d);
    default:
      untranslated();
    }
  }
  /// FEQ, FLT, FLE. A NaN operand gives up (its flags are the interpreter's); ucomiss raises
  /// no IEEE flag on ordered operands.
  void fp_compare(const Decoded& d) {
    m_enc.alu_rr(0x31, RCX, RCX);
    get_x(0, f_reg(d.rs1));
    ucomiss(0, f_reg(d.rs2)); // ordered: CF a < b, ZF a == b
    m_bail.push_back(m_enc.jcc(P));
    m_enc.setcc(d.op == Op::FEQ_S ? E : d.op == Op::FLT_S ? B : BE, RCX);
    put(x_reg(d.rd), RCX);
  }
  /// FMIN, FMAX. A NaN operand gives up; equal operands (+0 and -0, or the same value): fmin
  /// takes the sign of either (or), fmax of both (and).
  void fp_min_max(const Decoded& d) {
    const bool is_max = d.op == Op::FMAX_S;
    get_x(0, f_reg(d.rs1));
    ucomiss(0, f_reg(d.rs2));
    m_bail.push_back(m_enc.jcc(P));
    get_f(RAX, f_reg(d.rs1)); // (moves keep the flags)
    get_f(RCX, f_reg(d.rs2));
    const size_t ne = m_enc.jcc(NE);
    m_enc.alu_rr(is_max ? 0x21 : 0x09, RAX, RCX);
    const size_t done = m_enc.jmp();
    m_enc.bind(ne);
    // rs1 < rs2 (below): fmin keeps rax, fmax takes rcx; above: the other way.
    const size_t keep = m_enc.jcc(is_max ? A : B);
    m_enc.mov_rr32(RAX, RCX);
    m_enc.bind(keep);
    m_enc.bind(done);
    put_f(f_reg(d.rd), RAX);
  }

  void imul(Reg dst, const Loc& l) {
    if (l.in_reg)
      m_enc.imul_rr(dst, static_cast<Reg>(l.reg));
    else
      m_enc.imul_mem(dst, l.mem);
  }
  void alu3(uint8_t opc, const Decoded& d) {
    get(RAX, x_reg(d.rs1));
    alu(opc, RAX, x_reg(d.rs2));
    put(x_reg(d.rd), RAX);
  }
  void alu_imm(unsigned n, const Decoded& d, uint32_t imm) {
    get(RAX, x_reg(d.rs1));
    if (n != 0 || imm != 0)
      m_enc.alu_imm(n, RAX, imm);
    put(x_reg(d.rd), RAX);
  }
  /// xmm0 = f[rs1] op f[rs2]; a NaN result canonical.
  void fp_arith(uint8_t opc, const Decoded& d) {
    get_x(0, f_reg(d.rs1));
    ss(opc, 0, f_reg(d.rs2));
    store_canonical(d.rd);
  }
  /// xmm0 = f[rs1] * f[rs2] +- f[rs3] with one rounding. A NaN result gives up: the
  /// interpreter adds NV for inf * 0 with a quiet NaN addend, which the host does not raise.
  void fp_fma(uint8_t opc, const Decoded& d) {
    get_x(0, f_reg(d.rs1));
    const Loc b = f_reg(d.rs2), c = f_reg(d.rs3);
    unsigned v = XMM_SCRATCH2;
    if (b.in_reg)
      v = b.reg;
    else
      m_enc.movd_load(XMM_SCRATCH2, b.mem);
    if (c.in_reg)
      m_enc.vex_fma213(opc, 0, v, nullptr, c.reg);
    else
      m_enc.vex_fma213(opc, 0, v, &c.mem, 0);
    m_enc.ucomiss_rr(0, 0);
    m_bail.push_back(m_enc.jcc(P));
    put_x(f_reg(d.rd), 0);
  }
  void store_canonical(unsigned rd) {
    m_enc.ucomiss_rr(0, 0); // (a result is never a signalling NaN: no flag)
    const size_t nan = m_enc.jcc(P);
    put_x(f_reg(rd), 0);
    const size_t done = m_enc.jmp();
    m_enc.bind(nan);
    m_enc.mov_imm32(RAX, cpu::fp::CANONICAL_NAN);
    put_f(f_reg(rd), RAX);
    m_enc.bind(done);
  }
  /// The lane's load of `size` bytes at x[rs1] + imm (access()), its segment into the table;
  /// `read(reg, mem)` loads the value into reg, put into x[rd] or f[rd].
  template <typename Read>
  void load(const Decoded& d, unsigned load_index, unsigned size, Read&& read, bool to_f) {
    access(d, size, m_bail);
    // The segment, for LaneMemory::replay_load().
    m_enc.mov_rr32(RCX, RAX);
    m_enc.shift_imm(5, RCX, m_layout.seg_shift);
    m_enc.store32({SEGS, static_cast<int32_t>(load_index * RunTranslator::MAX_LANES * 4)}, RCX);
    m_enc.alu_imm(4, RAX, (1u << GlobalMemory::PAGE_BITS) - 1);
    read(RCX, Mem{RDX, 0, RAX, 1});
    if (to_f)
      put_f(f_reg(d.rd), RCX);
    else
      put(x_reg(d.rd), RCX);
  }

  /// The lane's access of `size` bytes at x[rs1] + imm: eax its physical address, rdx its DMI
  /// page; a misaligned address, a stack overflow or a page without DMI jumps to one of `out`.
  void access(const Decoded& d, unsigned size, std::vector<size_t>& out) {
    get(RAX, x_reg(d.rs1));
    if (d.imm)
      m_enc.alu_imm(0, RAX, static_cast<uint32_t>(d.imm));
    if (size > 1) {
      m_enc.test_imm(RAX, size - 1);
      out.push_back(m_enc.jcc(NE));
    }
    translate_address(size, out);
    m_enc.mov_rr32(RDX, RAX);
    m_enc.shift_imm(5, RDX, GlobalMemory::PAGE_BITS);
    m_enc.load64(RDX, {PAGES, 0, RDX, 8});
    m_enc.test_rr(RDX, RDX, true);
    out.push_back(m_enc.jcc(E));
  }
  /// eax: a virtual address -> its physical one (LaneMemory::translate); a stack overflow jumps
  /// to one of `out`.
  void translate_address(unsigned size, std::vector<size_t>& out) {
    // off = a - SIMT_STACK_VBASE; outside the region: the address itself.
    m_enc.lea(RCX, {RAX, static_cast<int32_t>(0u - SIMT_STACK_VBASE)});
    m_enc.alu_imm(7, RCX, m_layout.stack_region);
    const size_t global = m_enc.jcc(AE);
    m_enc.alu_imm(5, RCX, m_layout.stack_low); // o = off - low; below: a stack overflow
    out.push_back(m_enc.jcc(B));
    // paddr = base + ((o >> 2) * slots + slot) * 4 + (o & 3)
    m_enc.mov_rr32(RAX, RCX);
    m_enc.shift_imm(5, RAX, 2);
    m_enc.imul_imm(RAX, RAX, m_layout.slots);
    m_enc.alu_mem(0x03, RAX, rz(RZ_SLOT));
    m_enc.shift_imm(4, RAX, 2);
    if (size < 4) {
      m_enc.alu_imm(4, RCX, 3);
      m_enc.alu_rr(0x01, RAX, RCX);
    }
    m_enc.alu_imm(0, RAX, m_layout.stack_base);
    m_enc.bind(global);
  }

  Encoder& m_enc;
  const LaneMemory::Layout& m_layout;
  std::vector<size_t>& m_bail;
  int8_t m_host[REGS];
};

/// The prefix of a run that is translated (up to the first word it does not handle, and within
/// the table sizes) and, per guest register, its uses and whether the prefix reads it before it
/// writes it.
struct Prefix {
  unsigned count = 0, loads = 0, saved = 0;
  unsigned stored = 0; ///< its last instruction is a store of this many bytes (0: none)
  unsigned uses[REGS] = {};
  bool read_first[REGS] = {}, written[REGS] = {};
};

/// The prefix of the `len` words `d`; sets `t`'s save_off, host_fp, uses_fp and store_size.
/// `end_after_sp`: it ends after the first word whose rd field is sp.
Prefix scan_prefix(RunTranslator::Run& t, const Decoded* d, uint32_t len, bool end_after_sp) {
  Prefix p;
  bool ended_at_sp = false;
  const auto count_reads = [&](const Operands& o) {
    for (int reg : {o.rs1, o.rs2, o.rs3})
      if (reg >= 0) {
        ++p.uses[reg];
        p.read_first[reg] |= !p.written[reg];
      }
  };
  for (; p.count < len; ++p.count) {
    const Decoded& w = d[p.count];
    const Kind k = kind_of(w);
    if (k == Kind::NONE)
      break;
    const bool is_load = k == Kind::LOAD || k == Kind::FLOAD;
    if (is_load && p.loads == RunTranslator::MAX_LOADS)
      break;
    const Operands o = operands(w);
    const bool fresh = o.rd >= 0 && o.rd != cpu::X_SINK && !p.written[o.rd];
    if (fresh && p.saved == RunTranslator::MAX_SAVED)
      break;
    count_reads(o);
    if (fresh) {
      p.written[o.rd] = true;
      t.save_off[p.saved++] =
          static_cast<uint16_t>(o.rd >= F_BASE ? f_off(static_cast<unsigned>(o.rd - F_BASE))
                                               : x_off(static_cast<unsigned>(o.rd)));
    }
    if (o.rd >= 0)
      ++p.uses[o.rd];
    p.loads += is_load;
    t.host_fp |= k == Kind::FP_HOST;
    t.uses_fp |= k == Kind::FP_HOST || k == Kind::FP_OTHER || k == Kind::FLOAD;
    if (end_after_sp && w.rd == SP_FIELD) {
      ended_at_sp = true; // (an f2 destination too, as the run loop counts it)
      ++p.count;
      break;
    }
  }
  // The store that ends the run, staged (it needs its operands; it writes no register).
  p.stored = p.count < len && !ended_at_sp ? store_size(d[p.count]) : 0;
  if (p.stored) {
    count_reads(operands(d[p.count]));
    t.uses_fp |= d[p.count].op == Op::FSW;
    t.store_size = static_cast<uint8_t>(p.stored);
    ++p.count;
  }
  return p;
}

/// The guest registers held in host registers during a lane's run.
struct HostRegs {
  std::vector<int> xs, fs;
};

/// Host registers for the most used guest registers (x0 and the sink stay in memory).
HostRegs assign_host_registers(const Prefix& p, RunEmitter& body) {
  HostRegs h;
  for (int g = 1; g < 32; ++g)
    if (p.uses[g])
      h.xs.push_back(g);
  for (int g = F_BASE; g < REGS; ++g)
    if (p.uses[g])
      h.fs.push_back(g);
  const auto by_uses = [&](int a, int b) {
    return p.uses[a] != p.uses[b] ? p.uses[a] > p.uses[b] : a < b;
  };
  std::sort(h.xs.begin(), h.xs.end(), by_uses);
  std::sort(h.fs.begin(), h.fs.end(), by_uses);
  h.xs.resize(std::min(h.xs.size(), std::size(X_HOST)));
  h.fs.resize(std::min<size_t>(h.fs.size(), F_HOST_COUNT));
  for (size_t i = 0; i < h.xs.size(); ++i)
    body.assign(h.xs[i], X_HOST[i]);
  for (size_t i = 0; i < h.fs.size(); ++i)
    body.assign(h.fs[i], static_cast<int>(F_HOST_FIRST + i));
  return h;
}

/// The callee-saved registers; the arguments in the red zone; lane 0.
void emit_prologue(Encoder& e) {
  for (Reg reg : {RBX, RBP, R12, R13, R14, R15})
    e.push(reg);
  e.store64(rz(RZ_ARGS), RDI);
  e.load64(PAGES, {RDI, static_cast<int32_t>(offsetof(RunLanes, pages))});
  e.load64(RAX, {RDI, static_cast<int32_t>(offsetof(RunLanes, save))});
  e.store64(rz(RZ_SAVE), RAX);
  e.load64(SEGS, {RDI, static_cast<int32_t>(offsetof(RunLanes, segs))});
  e.store_imm32(rz(RZ_LANE), 0);
}

/// The lane: its state and slot (and StagedStore); its registers into host registers; the
/// registers the run writes, saved (`save_off`).
void emit_lane_entry(Encoder& e, RunEmitter& body, const Prefix& p, const HostRegs& h,
                     const uint16_t* save_off) {
  e.load64(RCX, rz(RZ_ARGS));
  e.load32(RAX, rz(RZ_LANE));
  e.load64(RDX, {RCX, static_cast<int32_t>(offsetof(RunLanes, state))});
  e.load64(LANE_STATE, {RDX, 0, RAX, 8});
  e.load64(RDX, {RCX, static_cast<int32_t>(offsetof(RunLanes, slot))});
  e.load32(RDX, {RDX, 0, RAX, 4});
  e.store32(rz(RZ_SLOT), RDX);
  if (p.stored) {
    e.load64(RDX, {RCX, static_cast<int32_t>(offsetof(RunLanes, store))});
    e.shift_imm(4, RAX, 4, true); // lane * sizeof(StagedStore)
    e.alu_rr(0x01, RDX, RAX, true);
    e.store64(rz(RZ_STORE), RDX);
  }
  // (A register the run writes before it reads it needs no load: every write is taken.)
  for (int g : h.xs)
    if (p.read_first[g])
      body.get(static_cast<Reg>(body.loc(g).reg), {false, 0, {LANE_STATE, x_off(g)}});
  for (int g : h.fs)
    if (p.read_first[g])
      body.get_x(body.loc(g).reg, {false, 0, {LANE_STATE, f_off(g - F_BASE)}});
  e.load64(RAX, rz(RZ_SAVE));
  for (unsigned i = 0; i < p.saved; ++i) {
    e.load32(RCX, {LANE_STATE, save_off[i]});
    e.store32({RAX, static_cast<int32_t>(4 * i)}, RCX);
  }
  if (p.saved) {
    e.lea(RAX, {RAX, static_cast<int32_t>(4 * p.saved)}, true);
    e.store64(rz(RZ_SAVE), RAX);
  }
}

/// The registers the run wrote, back from host registers.
void emit_lane_exit(RunEmitter& body, const Prefix& p, const HostRegs& h) {
  for (int g : h.xs)
    if (p.written[g])
      body.put({false, 0, {LANE_STATE, x_off(g)}}, static_cast<Reg>(body.loc(g).reg));
  for (int g : h.fs)
    if (p.written[g])
      body.put_x({false, 0, {LANE_STATE, f_off(g - F_BASE)}}, body.loc(g).reg);
}

/// The next lane (back to `loop`) until RunLanes::n; returns 0, or on a jump in `bail`
/// 1 + the lane.
void emit_epilogue(Encoder& e, size_t loop, const std::vector<size_t>& bail) {
  e.alu_imm(0, SEGS, 4, true);
  e.load32(RAX, rz(RZ_LANE));
  e.inc(RAX);
  e.store32(rz(RZ_LANE), RAX);
  e.load64(RCX, rz(RZ_ARGS));
  e.alu_mem(0x3b, RAX, {RCX, static_cast<int32_t>(offsetof(RunLanes, n))});
  e.jcc_to(B, loop);
  e.alu_rr(0x31, RAX, RAX);
  const size_t out = e.here();
  for (Reg reg : {R15, R14, R13, R12, RBP, RBX})
    e.pop(reg);
  e.ret();
  // Give up: 1 + the lane.
  const size_t give_up = e.here();
  e.load32(RAX, rz(RZ_LANE));
  e.inc(RAX);
  e.bind(e.jmp(), out);
  for (size_t at : bail)
    e.bind(at, give_up);
}

/// The host code of prefix `p` of the run at `pc` (`d`: its words; `save_off`: the saved
/// registers' offsets), a RunTranslator::Code.
std::vector<uint8_t> emit_run(const Prefix& p, const uint16_t* save_off, const Decoded* d,
                              uint32_t pc, const LaneMemory::Layout& layout) {
  Encoder e;
  std::vector<size_t> bail;
  RunEmitter body(e, layout, bail);
  const HostRegs h = assign_host_registers(p, body);
  emit_prologue(e);
  const size_t loop = e.here();
  emit_lane_entry(e, body, p, h, save_off);
  unsigned li = 0;
  for (unsigned i = 0; i < p.count - (p.stored ? 1 : 0); ++i) {
    const Kind k = kind_of(d[i]);
    body.insn(d[i], pc + 4 * i, li);
    li += k == Kind::LOAD || k == Kind::FLOAD;
  }
  if (p.stored)
    body.store(d[p.count - 1], p.stored);
  emit_lane_exit(body, p, h);
  emit_epilogue(e, loop, bail);
  return std::move(e.code);
}

} // namespace

bool RunTranslator::available() {
  return GRUG_TRANSLATE != 0;
}

RunTranslator::RunTranslator(const LaneMemory& memory, const cpu::DecodeCache& dcache,
                             bool end_after_sp)
    : m_memory(memory), m_dcache(dcache), m_end_after_sp(end_after_sp), m_runs(RUNS) {
#if GRUG_TRANSLATE
  // Two views of one memory file: the code is written through one and run through the other,
  // so no page is ever writable and executable (W^X) and installing needs no system call.
  const int fd = memfd_create("grug-runs", MFD_CLOEXEC);
  if (fd < 0)
    return;
  if (ftruncate(fd, static_cast<off_t>(ARENA_BYTES)) == 0) {
    void* w = mmap(nullptr, ARENA_BYTES, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    void* x = mmap(nullptr, ARENA_BYTES, PROT_READ | PROT_EXEC, MAP_SHARED, fd, 0);
    if (w != MAP_FAILED && x != MAP_FAILED) {
      m_write = static_cast<uint8_t*>(w);
      m_arena = static_cast<uint8_t*>(x);
    } else {
      if (w != MAP_FAILED)
        munmap(w, ARENA_BYTES);
      if (x != MAP_FAILED)
        munmap(x, ARENA_BYTES);
    }
  }
  close(fd);
#endif
}

RunTranslator::~RunTranslator() {
#if GRUG_TRANSLATE
  if (m_arena) {
    munmap(m_arena, ARENA_BYTES);
    munmap(m_write, ARENA_BYTES);
  }
#endif
}

RunTranslator::Code RunTranslator::install(const std::vector<uint8_t>& code) {
  if (!m_arena || m_used + code.size() > ARENA_BYTES)
    return nullptr;
  std::memcpy(m_write + m_used, code.data(), code.size());
  const auto fn = reinterpret_cast<Code>(m_arena + m_used);
  m_used = (m_used + code.size() + 63) / 64 * 64;
  return fn;
}

void RunTranslator::translate(Run& r, uint32_t pc, uint32_t len, const cpu::Decoded* d,
                              uint64_t gen) {
  Run t;
  t.pc = pc;
  t.len = len;
  t.generation = gen;
  r = t; // (not translated, until it is)
  if (!m_arena)
    return;
  const Prefix p = scan_prefix(t, d, len, m_end_after_sp);
  if (p.count < MIN_LENGTH)
    return;
  const std::vector<uint8_t> host = emit_run(p, t.save_off, d, pc, m_memory.layout());
  Code code = install(host);
  if (!code && m_arena) {
    // The arena is full: every translation goes (each is made again on its next use).
    std::fill(m_runs.begin(), m_runs.end(), Run{});
    m_used = 0;
    code = install(host);
  }
  if (!code) {
    r = t;
    return;
  }
  t.count = p.count;
  t.loads = p.loads;
  t.saved = p.saved;
  t.code = code;
  const Kind last = kind_of(d[p.count - 1]);
  t.last_load = !p.stored && (last == Kind::LOAD || last == Kind::FLOAD);
  r = t;
  ++m_translated;
}

} // namespace simt
