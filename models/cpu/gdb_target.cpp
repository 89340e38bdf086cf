#include "models/cpu/gdb_target.h"

#include "models/cpu/csr.h"
#include "models/cpu/csr_numbers.h"
#include "models/cpu/isa.h"

#include <fmt/format.h>

namespace cpu::gdb {

namespace {

struct CsrName {
  uint32_t num;
  const char* name;
};
#define CSR_ROW(id, num, name) {num, name},
constexpr CsrName CSRS[] = {GRUG_CPU_CSRS(CSR_ROW)};
#undef CSR_ROW

bool is_fp_csr(uint32_t csr) {
  return csr == csr::FFLAGS || csr == csr::FRM || csr == csr::FCSR;
}

std::vector<Register> make_registers() {
  std::vector<Register> regs;
  for (unsigned i = 0; i < 32; ++i)
    regs.push_back({i, x_reg_name(i), i == 2 ? "data_ptr" : "int", "general", "cpu"});
  regs.push_back({PC_REGNUM, "pc", "code_ptr", "general", "cpu"});
  for (unsigned i = 0; i < 32; ++i)
    regs.push_back({FIRST_FP_REGNUM + i, f_reg_name(i), "ieee_single", "float", "fpu"});
  for (const CsrName& c : CSRS)
    regs.push_back({FIRST_CSR_REGNUM + c.num, c.name, "int", is_fp_csr(c.num) ? "float" : "csr",
                    is_fp_csr(c.num) ? "fpu" : "csr"});
  return regs;
}

std::string make_xml() {
  std::string xml = "<?xml version=\"1.0\"?>\n<!DOCTYPE target SYSTEM \"gdb-target.dtd\">\n"
                    "<target version=\"1.0\">\n<architecture>riscv:rv32</architecture>\n";
  for (const char* feature : {"cpu", "fpu", "csr"}) {
    xml += fmt::format("<feature name=\"org.gnu.gdb.riscv.{}\">\n", feature);
    for (const Register& r : registers())
      if (std::string(r.feature) == feature)
        xml += fmt::format("  <reg name=\"{}\" bitsize=\"32\" regnum=\"{}\" type=\"{}\" "
                           "group=\"{}\"/>\n",
                           r.name, r.regnum, r.type, r.group);
    xml += "</feature>\n";
  }
  xml += "</target>\n";
  return xml;
}

} // namespace

const std::vector<Register>& registers() {
  static const std::vector<Register> regs = make_registers();
  return regs;
}

const std::string& target_xml() {
  static const std::string xml = make_xml();
  return xml;
}

bool read_register(const HartState& s, unsigned regnum, uint32_t& value) {
  if (regnum < 32) {
    value = regnum == 0 ? 0 : s.x[regnum];
    return true;
  }
  if (regnum == PC_REGNUM) {
    value = s.pc;
    return true;
  }
  if (regnum < FIRST_CSR_REGNUM) {
    value = s.f[regnum - FIRST_FP_REGNUM];
    return true;
  }
  const uint32_t csr = regnum - FIRST_CSR_REGNUM;
  switch (csr) {
  case csr::FFLAGS:
    value = s.fflags;
    return true;
  case csr::FRM:
    value = s.frm;
    return true;
  case csr::FCSR:
    value = s.frm << 5 | s.fflags;
    return true;
  default:
    for (const CsrName& c : CSRS)
      if (c.num == csr)
        return csr_read(s, csr, value);
    return false;
  }
}

bool write_register(HartState& s, unsigned regnum, uint32_t value) {
  if (regnum < 32) {
    if (regnum != 0)
      s.x[regnum] = value;
    return true;
  }
  if (regnum == PC_REGNUM) {
    s.pc = value;
    return true;
  }
  if (regnum < FIRST_CSR_REGNUM) {
    s.f[regnum - FIRST_FP_REGNUM] = value;
    return true;
  }
  const uint32_t csr = regnum - FIRST_CSR_REGNUM;
  switch (csr) {
  case csr::FFLAGS:
    s.fflags = value & 0x1f;
    return true;
  case csr::FRM:
    s.frm = value & 7;
    return true;
  case csr::FCSR:
    s.fflags = value & 0x1f;
    s.frm = (value >> 5) & 7;
    return true;
  default:
    for (const CsrName& c : CSRS)
      if (c.num == csr) {
        (void)csr_write(s, csr, value); // read-only ones keep their value
        return true;
      }
    return false;
  }
}

} // namespace cpu::gdb
