#include "models/cpu/csr.h"

namespace cpu {

namespace {
bool is_fp_csr(uint32_t csr) {
  return csr == csr::FFLAGS || csr == csr::FRM || csr == csr::FCSR;
}
uint64_t merge(uint64_t old, uint32_t v, bool high) {
  return high ? (old & 0xffffffffull) | (uint64_t{v} << 32) : (old & ~0xffffffffull) | v;
}
} // namespace

const char* exception_name(Exception e) {
  switch (e) {
  case Exception::INSN_MISALIGNED:
    return "instruction address misaligned";
  case Exception::INSN_ACCESS:
    return "instruction access fault";
  case Exception::ILLEGAL_INSN:
    return "illegal instruction";
  case Exception::BREAKPOINT:
    return "breakpoint";
  case Exception::LOAD_MISALIGNED:
    return "load address misaligned";
  case Exception::LOAD_ACCESS:
    return "load access fault";
  case Exception::STORE_MISALIGNED:
    return "store address misaligned";
  case Exception::STORE_ACCESS:
    return "store access fault";
  case Exception::ECALL_M:
    return "environment call from M-mode";
  }
  return "exception";
}

bool csr_read(const HartState& s, uint32_t csr, uint32_t& v) {
  if (is_fp_csr(csr) && !(s.mstatus & mstatus::FS))
    return false;
  switch (csr) {
  case csr::FFLAGS:
    v = s.fflags;
    return true;
  case csr::FRM:
    v = s.frm;
    return true;
  case csr::FCSR:
    v = (s.frm << 5) | s.fflags;
    return true;
  case csr::MSTATUS:
    v = s.mstatus | mstatus::MPP |
        (((s.mstatus & mstatus::FS) == mstatus::FS_DIRTY) ? mstatus::SD : 0);
    return true;
  case csr::MSTATUSH:
    v = 0;
    return true;
  case csr::MISA:
    v = MISA_VALUE;
    return true;
  case csr::MIE:
    v = s.mie;
    return true;
  case csr::MIP:
    v = s.mip;
    return true;
  case csr::MTVEC:
    v = s.mtvec;
    return true;
  case csr::MSCRATCH:
    v = s.mscratch;
    return true;
  case csr::MEPC:
    v = s.mepc;
    return true;
  case csr::MCAUSE:
    v = s.mcause;
    return true;
  case csr::MTVAL:
    v = s.mtval;
    return true;
  case csr::MCYCLE:
  case csr::CYCLE:
    v = static_cast<uint32_t>(s.cycle());
    return true;
  case csr::MCYCLEH:
  case csr::CYCLEH:
    v = static_cast<uint32_t>(s.cycle() >> 32);
    return true;
  case csr::MINSTRET:
  case csr::INSTRET:
    v = static_cast<uint32_t>(s.instret);
    return true;
  case csr::MINSTRETH:
  case csr::INSTRETH:
    v = static_cast<uint32_t>(s.instret >> 32);
    return true;
  case csr::MVENDORID:
  case csr::MARCHID:
  case csr::MIMPID:
    v = 0;
    return true;
  case csr::MHARTID:
    v = s.mhartid;
    return true;
  default:
    if (csr::is_pmp(csr)) {
      v = 0; // no PMP entries: read-only zero
      return true;
    }
    return s.csr_ext && s.csr_ext->read_csr(s, csr, v);
  }
}

bool csr_write(HartState& s, uint32_t csr, uint32_t v) {
  if ((csr >> 10) == 3)
    return false; // read-only range
  if (is_fp_csr(csr)) {
    if (!(s.mstatus & mstatus::FS))
      return false;
    s.mstatus |= mstatus::FS_DIRTY;
  }
  switch (csr) {
  case csr::FFLAGS:
    s.fflags = v & 0x1f;
    return true;
  case csr::FRM:
    s.frm = v & 7;
    return true;
  case csr::FCSR:
    s.fflags = v & 0x1f;
    s.frm = (v >> 5) & 7;
    return true;
  case csr::MSTATUS:
    s.mstatus = v & mstatus::WRITABLE;
    return true;
  case csr::MSTATUSH: // no writable field (little-endian, no MBE)
  case csr::MISA:     // WARL: the extensions cannot be changed
    return true;
  case csr::MIE:
    s.mie = v & irq::MIE_WRITABLE;
    return true;
  case csr::MIP:
    return true; // MEIP/MTIP/MSIP are set by the platform only
  case csr::MTVEC:
    s.mtvec = v & ~2u;
    return true; // modes 0 (direct) and 1 (vectored)
  case csr::MSCRATCH:
    s.mscratch = v;
    return true;
  case csr::MEPC:
    s.mepc = v & ~3u;
    return true;
  case csr::MCAUSE:
    s.mcause = v;
    return true;
  case csr::MTVAL:
    s.mtval = v;
    return true;
  case csr::MCYCLE:
  case csr::MCYCLEH:
    // Retiring this instruction adds one cycle; the next instruction reads `v`.
    s.cycle_offset = merge(s.cycle() + 1, v, csr == csr::MCYCLEH) - (s.instret + 1);
    return true;
  case csr::MINSTRET:
  case csr::MINSTRETH:
    s.instret = merge(s.instret + 1, v, csr == csr::MINSTRETH) - 1;
    return true;
  default:
    if (csr::is_pmp(csr))
      return true; // WARL read-only zero: the write is ignored
    return s.csr_ext && s.csr_ext->write_csr(s, csr, v);
  }
}

bool csr_instruction(HartState& s, const Decoded& d, uint32_t& old) {
  const uint32_t csr = static_cast<uint32_t>(d.imm) & 0xfff;
  const bool immediate = d.op == Op::CSRRWI || d.op == Op::CSRRSI || d.op == Op::CSRRCI;
  const uint32_t operand = immediate ? d.rs1 : s.x[d.rs1];
  const bool is_rw = d.op == Op::CSRRW || d.op == Op::CSRRWI;
  const bool writes = is_rw || d.rs1 != 0;
  if (writes && (csr >> 10) == 3)
    return false;
  if (!csr_read(s, csr, old))
    return false;
  if (!writes)
    return true;
  uint32_t value = operand;
  if (d.op == Op::CSRRS || d.op == Op::CSRRSI)
    value = old | operand;
  else if (d.op == Op::CSRRC || d.op == Op::CSRRCI)
    value = old & ~operand;
  return csr_write(s, csr, value);
}

} // namespace cpu
