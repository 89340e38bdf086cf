#pragma once
/// A hart as GDB sees it: the RV32IMF register set in GDB's RISC-V numbering (x0..x31 0..31,
/// pc 32, f0..f31 33..64, CSR n at 65 + n, so fflags 66, frm 67, fcsr 68 and mstatus 833)
/// and the target description (target.xml: org.gnu.gdb.riscv.cpu, .fpu and .csr) that names
/// them, for a GDB remote stub of any core that runs the ISA model.

#include "models/cpu/hart_state.h"

#include <cstdint>
#include <string>
#include <vector>

namespace cpu::gdb {

/// GDB's first CSR register number (RISCV_FIRST_CSR_REGNUM): CSR n is register 65 + n.
constexpr unsigned FIRST_CSR_REGNUM = 65;
constexpr unsigned PC_REGNUM = 32;
constexpr unsigned FIRST_FP_REGNUM = 33;

struct Register {
  unsigned regnum;
  std::string name;
  const char* type;    ///< "int", "code_ptr", "data_ptr", "ieee_single"
  const char* group;   ///< "general", "float", "csr"
  const char* feature; ///< "cpu", "fpu", "csr" (org.gnu.gdb.riscv.<feature>)
};

/// Every register of the description, in register-number order: the order of the `g` packet.
const std::vector<Register>& registers();
/// The target description XML.
const std::string& target_xml();
/// The register numbered `regnum` of `s`; false for a number the description does not have.
/// The FP CSRs read whatever mstatus.FS says.
bool read_register(const HartState& s, unsigned regnum, uint32_t& value);
/// Writes it (x0 and read-only CSRs ignore the value, WARL fields keep legal values); false
/// for an unknown number.
bool write_register(HartState& s, unsigned regnum, uint32_t value);

} // namespace cpu::gdb
