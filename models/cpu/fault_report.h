#pragma once
/// The report of a fault that stops a run (unhandled trap, bus error, runaway): which
/// hart, where, what instruction, in which function.

#include "models/cpu/csr_numbers.h"

#include <cstdint>
#include <string>

namespace cpu {

class ElfImage;
struct HartState;

struct FaultReport {
  std::string kind; ///< "illegal instruction", "instruction limit reached", ...
  std::string core; ///< "host hart 0", "simt core 3 warp 1 lane 5"
  uint32_t pc = 0;
  uint32_t insn = 0;
  bool insn_valid = false;
  std::string disasm; ///< disassembly of insn (empty when it could not be fetched)
  std::string where;  ///< symbol+offset of pc
  uint32_t tval = 0;  ///< faulting address or instruction bits (mtval)
  std::string detail; ///< extra context (double fault, bus response, ...)

  /// One line: "fault: host hart 0: illegal instruction at 0x80000124 (main+0x1c):
  /// 0x00000000 unknown 0x00000000, mtval 0x0".
  std::string to_string() const;
};

/// Builds a report for exception `cause` at s.pc; `elf` (may be null) symbolizes.
FaultReport make_fault_report(const std::string& core, const HartState& s, Exception cause,
                              uint32_t tval, const uint32_t* insn, const ElfImage* elf,
                              std::string detail);

} // namespace cpu
