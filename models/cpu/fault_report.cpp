#include "models/cpu/fault_report.h"

#include "models/cpu/elf_image.h"
#include "models/cpu/hart_state.h"
#include "models/cpu/isa.h"

#include <fmt/format.h>

namespace cpu {

std::string FaultReport::to_string() const {
  std::string s = fmt::format("fault: {}: {} at 0x{:08x}", core, kind, pc);
  if (!where.empty())
    s += fmt::format(" ({})", where);
  if (insn_valid)
    s += fmt::format(": 0x{:08x} {}", insn, disasm);
  s += fmt::format(", mtval 0x{:x}", tval);
  if (!detail.empty())
    s += "; " + detail;
  return s;
}

FaultReport make_fault_report(const std::string& core, const HartState& s, Exception cause,
                              uint32_t tval, const uint32_t* insn, const ElfImage* elf,
                              std::string detail) {
  FaultReport r;
  r.kind = exception_name(cause);
  r.core = core;
  r.pc = s.pc;
  r.tval = tval;
  if (insn) {
    r.insn = *insn;
    r.insn_valid = true;
    r.disasm = disassemble(*insn, s.pc);
  }
  if (elf)
    r.where = elf->symbolize(s.pc);
  r.detail = std::move(detail);
  return r;
}

} // namespace cpu
