#pragma once
/// Architectural state of one RV32IMF hart (or one SIMT lane): register files, pc and the
/// machine-mode CSRs. Plain data: semantics (exec.h) operate on it, timing never does.

#include "models/cpu/csr_numbers.h"

#include <cstdint>

namespace cpu {

struct HartState;

/// CSRs beyond the standard set (e.g. SIMT identity CSRs): asked for numbers the ISA model
/// does not implement. Return false for "no such CSR" (an illegal instruction).
class CsrExtension {
public:
  virtual ~CsrExtension() = default;
  virtual bool read_csr(const HartState& s, uint32_t csr, uint32_t& value) = 0;
  virtual bool write_csr(HartState& s, uint32_t csr, uint32_t value) = 0;
};

struct HartState {
  uint32_t x[33] = {}; ///< x[32] is the sink that decode maps an x0 destination to
  uint32_t f[32] = {}; ///< single-precision bit patterns
  uint32_t pc = 0;
  uint32_t fflags = 0; ///< accrued exceptions NV DZ OF UF NX (bits 4..0)
  uint32_t frm = 0;
  uint32_t mstatus = 0;
  uint32_t mie = 0;
  uint32_t mip = 0;
  uint32_t mtvec = 0;
  uint32_t mepc = 0;
  uint32_t mcause = 0;
  uint32_t mtval = 0;
  uint32_t mscratch = 0;
  uint32_t mhartid = 0;
  uint64_t instret = 0;      ///< retired instructions (minstret)
  uint64_t cycle_offset = 0; ///< mcycle = instret + cycle_offset (CPI 1 plus slept cycles)
  bool in_trap = false;      ///< an exception was taken and no mret has run since
  CsrExtension* csr_ext = nullptr;

  /// Architectural reset: registers zero, FPU off, pc at `reset_pc`.
  void reset(uint32_t reset_pc, uint32_t hart_id) {
    *this = HartState{};
    pc = reset_pc;
    mhartid = hart_id;
  }
  uint64_t cycle() const { return instret + cycle_offset; }
};

} // namespace cpu
