#pragma once
/// What RunTranslator knows per RV32IMF operation: whether it translates it and how (kind_of),
/// the bytes a store writes, and the guest registers an instruction reads and writes.

#include "models/cpu/isa.h"

namespace simt::run_ops {

/// Whether an instruction is translated, and what it needs: INT, LOAD (x), FLOAD; FP_HOST is
/// rounded on the host FPU (RNE only; the host flags are checked), FP_OTHER is other F work.
enum class Kind { NONE, INT, LOAD, FLOAD, FP_HOST, FP_OTHER };

Kind kind_of(const cpu::Decoded& d);

/// The bytes a store writes (0: not a store).
unsigned store_size(const cpu::Decoded& d);

/// Guest register indices: 0..32 for x (32 the sink), F_BASE + n for f; REGS of them.
constexpr int F_BASE = 64;
constexpr int REGS = F_BASE + 32;

/// The registers an instruction reads and writes (-1: none).
struct Operands {
  int rd = -1, rs1 = -1, rs2 = -1, rs3 = -1;
};
/// Those of an instruction kind_of() translates or a store, read from the decode table's
/// operand template (cpu::InsnInfo::operands), as the disassembler and the trace read them.
Operands operands(const cpu::Decoded& d);

} // namespace simt::run_ops
