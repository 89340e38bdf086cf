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
  const int x1 = d.rs1, x2 = d.rs2, xd = d.rd, f1 = F_BASE + d.rs1, f2 = F_BASE + d.rs2,
            fd = F_BASE + d.rd;
  switch (d.op) {
  case Op::LUI:
  case Op::AUIPC:
    return {xd, -1, -1};
  case Op::ADDI:
  case Op::SLTI:
  case Op::SLTIU:
  case Op::XORI:
  case Op::ORI:
  case Op::ANDI:
  case Op::SLLI:
  case Op::SRLI:
  case Op::SRAI:
  case Op::LB:
  case Op::LH:
  case Op::LW:
  case Op::LBU:
  case Op::LHU:
    return {xd, x1, -1};
  case Op::FENCE:
  case Op::FENCE_I:
    return {};
  case Op::FLW:
  case Op::FCVT_S_W:
  case Op::FCVT_S_WU:
  case Op::FMV_W_X:
    return {fd, x1, -1};
  case Op::FSQRT_S:
    return {fd, f1, -1};
  case Op::FMV_X_W:
    return {xd, f1, -1};
  case Op::FMADD_S:
  case Op::FMSUB_S:
  case Op::FNMSUB_S:
  case Op::FNMADD_S:
    return {fd, f1, f2, F_BASE + d.rs3};
  case Op::FADD_S:
  case Op::FSUB_S:
  case Op::FMUL_S:
  case Op::FDIV_S:
  case Op::FSGNJ_S:
  case Op::FSGNJN_S:
  case Op::FSGNJX_S:
  case Op::FMIN_S:
  case Op::FMAX_S:
    return {fd, f1, f2};
  case Op::FEQ_S:
  case Op::FLT_S:
  case Op::FLE_S:
    return {xd, f1, f2};
  case Op::SB:
  case Op::SH:
  case Op::SW:
    return {-1, x1, x2};
  case Op::FSW:
    return {-1, x1, f2};
  default: // the integer register-register operations
    return {xd, x1, x2};
  }
}

} // namespace simt::run_ops
