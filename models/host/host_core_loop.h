#pragma once
/// HostCore's interpreter loop, included by host_core.cpp (the untraced loop) and
/// host_core_trace.cpp (the traced one): one definition, instantiated in two translation units
/// so that the traced copy does not take the compiler's inlining budget from the fast one.

#include "models/host/host_core.h"

#include <type_traits>

namespace host {

namespace detail {
/// What the trace line of an instruction needs from before it ran.
struct TraceNote {
  cpu::Decoded d;
  uint32_t addr;
  uint32_t stored;
};
struct NoNote {};
} // namespace detail

template <bool TRACE>
cpu::ExecResult HostCore::execute_loop(uint64_t budget, uint64_t& executed) {
  cpu::HartState& s = m_hart;
  Mem mem{*this, m_dmi_read.get(), m_dmi_write.get()};
  uint64_t n = 0;
  cpu::ExecResult r{s.pc, cpu::Event::NONE, cpu::Exception::INSN_MISALIGNED, 0};
  // The current code page is kept across instructions: pages stay put while running.
  uint32_t page_base = 1; // never a page address: forces the first lookup
  const cpu::Decoded* page = nullptr;
  while (n < budget) {
    const uint32_t pc = s.pc;
    if (__builtin_expect((pc & ~(cpu::DecodeCache::PAGE_SIZE - 1)) != page_base, 0)) {
      page = m_dcache.page(pc);
      if (!page) {
        r = {pc, cpu::Event::TRAP, cpu::Exception::INSN_ACCESS, pc};
        break;
      }
      page_base = pc & ~(cpu::DecodeCache::PAGE_SIZE - 1);
    }
    const cpu::Decoded& d = page[(pc & (cpu::DecodeCache::PAGE_SIZE - 1)) >> 2];
    // Traced: the word as it ran (a store may rewrite it), its address and a store's value.
    [[maybe_unused]] std::conditional_t<TRACE, detail::TraceNote, detail::NoNote> note;
    if constexpr (TRACE)
      note = {d, s.x[d.rs1] + static_cast<uint32_t>(d.imm),
              d.op == cpu::Op::FSW ? s.f[d.rs2] : s.x[d.rs2]};
    r = cpu::exec(d, s, mem);
    if (__builtin_expect(r.event != cpu::Event::NONE, 0)) {
      if (r.event != cpu::Event::TRAP && r.event != cpu::Event::ACCEL) {
        s.pc = r.next_pc;
        ++s.instret;
        ++n;
        if constexpr (TRACE)
          trace_retired(m_executed + n, note.d, pc, note.addr, note.stored);
      }
      break;
    }
    s.pc = r.next_pc;
    ++s.instret;
    ++n;
    if constexpr (TRACE)
      trace_retired(m_executed + n, note.d, pc, note.addr, note.stored);
  }
  executed = n;
  return r;
}

/// Instantiated in host_core_trace.cpp.
extern template cpu::ExecResult HostCore::execute_loop<true>(uint64_t budget, uint64_t& executed);

} // namespace host
