#include "models/simt/run_translator_ops.h"

#include "models/cpu/fpu.h"

namespace simt::run_ops {

using cpu::Decoded;
using cpu::Op;

namespace {

/// Whether the host has the fused multiply-add instructions (the same single rounding and
/// flags as the interpreter's std::fma, which uses them too where they exist).
bool host_has_fma() {
  static const bool has = __builtin_cpu_supports("fma");
  return has;
}

} // namespace

Kind kind_of(const Decoded& d) {
  switch (d.op) {
  case Op::LUI:
  case Op::AUIPC:
  case Op::ADDI:
  case Op::SLTI:
  case Op::SLTIU:
  case Op::XORI:
  case Op::ORI:
  case Op::ANDI:
  case Op::SLLI:
  case Op::SRLI:
  case Op::SRAI:
  case Op::ADD:
  case Op::SUB:
  case Op::SLL:
  case Op::SLT:
  case Op::SLTU:
  case Op::XOR:
  case Op::SRL:
  case Op::SRA:
  case Op::OR:
  case Op::AND:
  case Op::FENCE:
  case Op::FENCE_I:
  case Op::MUL:
  case Op::MULH:
  case Op::MULHSU:
  case Op::MULHU:
  case Op::DIV:
  case Op::DIVU:
  case Op::REM:
  case Op::REMU:
    return Kind::INT;
  case Op::LB:
  case Op::LH:
  case Op::LW:
  case Op::LBU:
  case Op::LHU:
    return Kind::LOAD;
  case Op::FLW:
    return Kind::FLOAD;
  case Op::FMADD_S:
  case Op::FMSUB_S:
  case Op::FNMSUB_S:
  case Op::FNMADD_S:
    if (!host_has_fma())
      return Kind::NONE;
    [[fallthrough]];
  case Op::FADD_S:
  case Op::FSUB_S:
  case Op::FMUL_S:
  case Op::FDIV_S:
  case Op::FSQRT_S:
  case Op::FCVT_S_W:
  case Op::FCVT_S_WU:
    // Rounded on the host FPU: RNE only (the dynamic mode is checked per run).
    return d.rm == cpu::fp::RNE || d.rm == cpu::fp::DYN ? Kind::FP_HOST : Kind::NONE;
  case Op::FSGNJ_S:
  case Op::FSGNJN_S:
  case Op::FSGNJX_S:
  case Op::FMIN_S:
  case Op::FMAX_S:
  case Op::FMV_X_W:
  case Op::FMV_W_X:
  case Op::FEQ_S:
  case Op::FLT_S:
  case Op::FLE_S:
    return Kind::FP_OTHER;
  default:
    return Kind::NONE;
  }
}

unsigned store_size(const Decoded& d) {
  switch (d.op) {
  case Op::SB:
    return 1;
  case Op::SH:
    return 2;
  case Op::SW:
  case Op::FSW:
    return 4;
  default:
    return 0;
  }
}

Operands operands(const Decoded& d) {
  // The decode table's operand template names them (its letters: insn_table.inc).
  Operands o;
  for (const char* t = cpu::insn_info(d.op).operands; *t; ++t)
    switch (*t) {
    case 'D':
      o.rd = d.rd;
      break;
    case 'S':
    case 'o': // imm(rs1): a load's or jalr's address
    case 'p': // imm(rs1): a store's address
      o.rs1 = d.rs1;
      break;
    case 'T':
      o.rs2 = d.rs2;
      break;
    case 'd':
      o.rd = F_BASE + d.rd;
      break;
    case 's':
      o.rs1 = F_BASE + d.rs1;
      break;
    case 't':
      o.rs2 = F_BASE + d.rs2;
      break;
    case 'r':
      o.rs3 = F_BASE + d.rs3;
      break;
    default: // immediates, CSR, rounding mode, punctuation
      break;
    }
  return o;
}

} // namespace simt::run_ops
