#pragma once
/// RV32IMF + Zicsr instruction set: the decode table (insn_table.inc) expanded into the
/// operation enum, per-instruction metadata, the decoder and the disassembler.

#include <cstdint>
#include <string>

namespace cpu {

/// Instruction formats of the base encoding (immediate layout and register fields).
enum class Format : uint8_t { R, R4, I, S, B, U, J };

/// Timing class: what a timing model charges an instruction with (latency table key).
enum class TimingClass : uint8_t {
  ALU,
  MUL,
  DIV,
  LOAD,
  STORE,
  BRANCH,
  JUMP,
  FPU,
  FMA,
  FDIV,
  FSQRT,
  FCVT,
  FCMP,
  FLOAD,
  FSTORE,
  CSR,
  SYSTEM,
  CUSTOM,
  COUNT
};

/// Operation identifiers, one per table row, plus ILLEGAL for words matching no row (a byte:
/// Decoded keeps 16 bytes).
enum class Op : uint8_t {
#define INSN(id, name, match, mask, fmt, timing, operands) id,
#include "models/cpu/insn_table.inc"
#undef INSN
  ILLEGAL,
  COUNT
};

/// One row of the decode table.
struct InsnInfo {
  Op op;
  const char* name;
  uint32_t match;
  uint32_t mask;
  Format format;
  TimingClass timing;
  const char* operands; ///< disassembly template (letters documented in insn_table.inc)
};

/// The decode table in table order; index i describes Op(i). `insn_table_size()` rows.
const InsnInfo* insn_table();
size_t insn_table_size();
/// Metadata of `op` (ILLEGAL has name "unknown").
const InsnInfo& insn_info(Op op);
const char* timing_class_name(TimingClass t);

/// A predecoded instruction: decoded once per static instruction, then shared by every
/// execution (every lane of a warp). Register fields are raw 5-bit numbers, except that an
/// integer destination x0 is mapped to the sink register 32 so semantics never test rd == 0.
struct Decoded {
  Op op = Op::ILLEGAL;
  uint8_t rd = 0;
  uint8_t rs1 = 0;
  uint8_t rs2 = 0;
  uint8_t rs3 = 0;
  uint8_t rm = 0;    ///< rounding-mode field (funct3) of FP instructions
  uint8_t flags = 0; ///< DECODED_* flags
  uint8_t run = 0;   ///< set by DecodeCache: its sequential_run() at this word
  int32_t imm = 0;   ///< sign-extended immediate; CSR number for CSR instructions
  uint32_t raw = 0;
};
static_assert(sizeof(Decoded) == 16, "Decoded is kept at 16 bytes for the predecode cache");

constexpr uint8_t X_SINK = 32; ///< register index written instead of x0
/// Decoded::flags bit: the word could not be fetched (exec raises an instruction access fault).
constexpr uint8_t DECODED_FETCH_FAULT = 1;
/// Decoded::flags bits: the instruction loads (LOAD, FLOAD) / stores (STORE, FSTORE) memory.
constexpr uint8_t DECODED_LOAD = 2;
constexpr uint8_t DECODED_STORE = 4;

/// Decodes one 32-bit word (ILLEGAL when no table row matches or when it is compressed).
Decoded decode(uint32_t insn);
/// objdump-like text such as "addi a0, a0, 1"; `pc` resolves branch and jump targets.
std::string disassemble(const Decoded& d, uint32_t pc);
std::string disassemble(uint32_t insn, uint32_t pc);
/// One line of an instruction trace for `d` retired at `pc` (index `n`: the n-th instruction
/// the hart retired): index, pc, word and disassembly, then what it wrote, from the decode
/// table's operand template: its destination register as the register files `x_after` and
/// `f_after` hold it, and for a load or store its address `addr` (x[rs1] + imm before it ran)
/// and a store's value `stored`, e.g.
/// `      53 0x80000070 (0xc907a603) lw a2, -880(a5)  a2 <- 0x00000000  mem 0x80000c90`. No
/// newline.
std::string trace_line(uint64_t n, const Decoded& d, uint32_t pc, const uint32_t* x_after,
                       const uint32_t* f_after, uint32_t addr, uint32_t stored);
/// ABI names: "a0", "ft3".
const char* x_reg_name(unsigned r);
const char* f_reg_name(unsigned r);
/// Standard CSR name ("mstatus") or nullptr when the number has no name here.
const char* csr_name(uint32_t csr);

} // namespace cpu
