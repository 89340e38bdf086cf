#pragma once
/// Trap entry for machine mode, and the rule that makes a trap a reported fault.

#include "models/cpu/hart_state.h"

#include <cstdint>

namespace cpu {

/// An exception nobody can handle: mtvec is still 0 (no handler installed). Any other
/// exception is taken, also one raised before the previous handler returned with mret (the
/// privileged spec has no double-fault rule in machine mode; the host core's runaway detector
/// stops a trap that repeats without progress, HostCore::Params::max_repeated_traps).
inline bool exception_unhandled(const HartState& s) {
  return s.mtvec == 0;
}

/// Takes a trap at s.pc: mepc, mcause, mtval, mstatus.MPIE <- MIE, MIE <- 0, pc <- mtvec
/// (vectored mode sends interrupts to base + 4 * cause).
inline void enter_trap(HartState& s, uint32_t cause, uint32_t tval) {
  const bool interrupt = cause & MCAUSE_INTERRUPT;
  s.mepc = s.pc;
  s.mcause = cause;
  s.mtval = tval;
  s.mstatus = (s.mstatus & ~(mstatus::MPIE | mstatus::MIE)) |
              ((s.mstatus & mstatus::MIE) ? mstatus::MPIE : 0);
  const uint32_t base = s.mtvec & ~3u;
  s.pc = (interrupt && (s.mtvec & 1)) ? base + 4 * (cause & ~MCAUSE_INTERRUPT) : base;
  if (!interrupt)
    s.in_trap = true;
}

/// The highest-priority interrupt that is pending, enabled and globally enabled (mcause
/// value), or 0 when none is.
inline uint32_t pending_interrupt(const HartState& s) {
  const uint32_t p = s.mip & s.mie;
  if (!p || !(s.mstatus & mstatus::MIE))
    return 0;
  if (p & irq::MEI)
    return MCAUSE_INTERRUPT | 11;
  if (p & irq::MSI)
    return MCAUSE_INTERRUPT | 3;
  return MCAUSE_INTERRUPT | 7;
}

} // namespace cpu
