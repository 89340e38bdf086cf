#pragma once
/// Zicsr access to the machine-mode CSRs of a HartState (csr_numbers.h lists them).

#include "models/cpu/hart_state.h"
#include "models/cpu/isa.h"

#include <cstdint>

namespace cpu {

/// Reads `csr`; false when it does not exist (or is an FP CSR while mstatus.FS is Off).
bool csr_read(const HartState& s, uint32_t csr, uint32_t& value);
/// Writes `csr` (WARL fields keep their legal values); false when it does not exist or is
/// read-only. A write to minstret/mcycle is what the next instruction reads.
bool csr_write(HartState& s, uint32_t csr, uint32_t value);
/// Executes a csrrw/csrrs/csrrc[i]: `old` gets the previous value; false -> illegal
/// instruction (no such CSR, or a write to a read-only one).
bool csr_instruction(HartState& s, const Decoded& d, uint32_t& old);

} // namespace cpu
