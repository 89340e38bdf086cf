/// The host core under a debugger (GdbStub): the checked interpreter loop, stops, wfi and the
/// end of the run. Nothing here runs without gdb.port: the fast loop is host_core_loop.h's.

#include "models/cpu/elf_image.h"
#include "models/host/host_core_loop.h"
#include "tlm/log.h"

#include <fmt/format.h>

#include <csignal>

namespace host {

namespace {

/// Memory for the checked loop: the core's accesses, each also checked against the
/// watchpoints once it succeeded.
template <typename M>
struct WatchMem {
  M& mem;
  GdbStub& stub;
  bool hit = false;
  template <typename T>
  cpu::MemStatus load(uint32_t a, T& v) {
    const cpu::MemStatus st = mem.load(a, v);
    if (st != cpu::MemStatus::FAULT && stub.watch_access(a, sizeof(T), false))
      hit = true;
    return st;
  }
  template <typename T>
  cpu::MemStatus store(uint32_t a, T v) {
    const cpu::MemStatus st = mem.store(a, v);
    if (st != cpu::MemStatus::FAULT && stub.watch_access(a, sizeof(T), true))
      hit = true;
    return st;
  }
};

/// The signal GDB is told for the fault that stopped the run.
int fault_signal(const std::optional<cpu::FaultReport>& f) {
  if (!f)
    return SIGSEGV;
  if (f->kind.find("illegal") != std::string::npos)
    return SIGILL;
  if (f->kind.find("misaligned") != std::string::npos)
    return SIGBUS;
  if (f->kind.find("breakpoint") != std::string::npos)
    return SIGTRAP;
  return SIGSEGV;
}

} // namespace

cpu::ExecResult HostCore::execute_debug(uint64_t budget, uint64_t& executed) {
  cpu::HartState& s = m_hart;
  cpu::ExecResult r{s.pc, cpu::Event::NONE, cpu::Exception::INSN_MISALIGNED, 0};
  executed = 0;
  if (const int sig = m_gdb->poll()) {
    m_gdb_signal = sig;
    return r;
  }
  if (!m_gdb_step && !m_gdb->has_points()) {
    m_gdb_resumed = false;
    return execute(budget, executed);
  }
  if (m_gdb_step)
    budget = 1;
  Mem mem{*this, m_dmi_read.get(), m_dmi_write.get()};
  WatchMem<Mem> wm{mem, *m_gdb};
  uint64_t n = 0;
  while (n < budget) {
    const uint32_t pc = s.pc;
    if (!m_gdb_resumed && m_gdb->breakpoint_at(pc)) {
      m_gdb_signal = SIGTRAP;
      break;
    }
    m_gdb_resumed = false;
    const cpu::Decoded* d = m_dcache.lookup(pc);
    if (!d) {
      r = {pc, cpu::Event::TRAP, cpu::Exception::INSN_ACCESS, pc};
      break;
    }
    const cpu::Decoded note = *d; // as it ran (a store may rewrite it)
    const uint32_t addr = s.x[note.rs1] + static_cast<uint32_t>(note.imm);
    const uint32_t stored = note.op == cpu::Op::FSW ? s.f[note.rs2] : s.x[note.rs2];
    wm.hit = false;
    r = cpu::exec(note, s, wm);
    const bool retired = r.event != cpu::Event::TRAP && r.event != cpu::Event::ACCEL;
    if (retired) {
      s.pc = r.next_pc;
      ++s.instret;
      ++n;
      if (m_trace)
        trace_retired(m_executed + n, note, pc, addr, stored);
    }
    if (wm.hit && retired)
      m_gdb_signal = SIGTRAP; // reported after the access, pc at the next instruction
    if (r.event != cpu::Event::NONE || m_gdb_signal)
      break;
  }
  executed = n;
  return r;
}

void HostCore::debug_after_block(const cpu::ExecResult& r, uint64_t executed) {
  if (m_gdb_step && (executed > 0 || r.event != cpu::Event::NONE))
    m_gdb_signal = SIGTRAP; // one instruction retired, or a trap or interrupt entered
  if (!m_gdb_signal)
    return;
  const int sig = m_gdb_signal;
  m_gdb_signal = 0;
  debug_stop(sig);
}

void HostCore::debug_stop(int signal) {
  m_gdb_step = false;
  // Every other process catches up with the core's local time before the debugger looks.
  m_qk.sync();
  switch (m_gdb->stop(signal)) {
  case GdbStub::Resume::STEP:
    m_gdb_step = true;
    m_gdb_resumed = true;
    break;
  case GdbStub::Resume::CONTINUE:
    m_gdb_resumed = true;
    break;
  case GdbStub::Resume::DETACH:
    m_gdb_resumed = false;
    break;
  case GdbStub::Resume::KILL: {
    cpu::FaultReport f;
    f.kind = "killed";
    f.core = core_name();
    f.pc = m_hart.pc;
    f.where = m_elf ? m_elf->symbolize(f.pc) : std::string();
    f.detail = "the debugger killed the run (GDB kill)";
    vp::log_warning(name(), "{}", f.to_string());
    m_fault = f;
    stop(Stop::KILLED);
    break;
  }
  }
}

void HostCore::debug_wfi() {
  // Slices of simulated time, so that Ctrl-C and a new debugger are seen during the sleep
  // (which they do not change: the hart only looks at the socket); when nothing else is left
  // to run no slice is taken (the deadlock ends the run as usual).
  const sc_core::sc_time slice = m_params.quantum * 10.0;
  while (!(m_hart.mip & m_hart.mie) && m_stop == Stop::RUNNING) {
    if (!sc_core::sc_pending_activity()) {
      wait(m_irq_event);
      continue;
    }
    wait(slice, m_irq_event);
    // A stop here leaves the hart asleep: resumed, it sleeps on until its interrupt, as if
    // the debugger had never looked.
    if (const int sig = m_gdb->poll())
      debug_stop(sig);
  }
}

void HostCore::debug_end() {
  if (!m_gdb->connected())
    return;
  switch (m_stop) {
  case Stop::EXIT:
    m_gdb->exited(m_exit_code);
    break;
  case Stop::FAULT:
  case Stop::LIMIT: {
    // Stopped where it faulted, for the debugger to look; any resume then ends it.
    const int sig = m_stop == Stop::LIMIT ? SIGXCPU : fault_signal(m_fault);
    m_qk.sync();
    if (m_gdb->stop(sig) != GdbStub::Resume::KILL)
      m_gdb->terminated(sig);
    break;
  }
  default:
    m_gdb->terminated(SIGKILL);
    break;
  }
}

uint32_t HostCore::gdb_transfer(uint32_t addr, uint8_t* data, uint32_t size, bool is_write) {
  uint32_t done = 0;
  while (done < size) { // in pieces that stay within a 4 KiB page
    const uint32_t a = addr + done;
    const uint32_t chunk = std::min(size - done, 0x1000u - (a & 0xfffu));
    tlm::tlm_generic_payload tx;
    tx.set_command(is_write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
    tx.set_address(a);
    tx.set_data_ptr(data + done);
    tx.set_data_length(chunk);
    tx.set_streaming_width(chunk);
    tx.set_byte_enable_ptr(nullptr);
    tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    const unsigned moved = bus->transport_dbg(tx);
    const uint32_t n = std::min<uint32_t>(moved, chunk);
    if (is_write) // code written by the debugger is decoded again
      for (uint32_t w = a & ~3u; w < a + n; w += 4)
        m_dcache.on_store(w, 4);
    done += n;
    if (moved < chunk)
      break;
  }
  return done;
}

uint32_t HostCore::gdb_read(uint32_t addr, uint8_t* data, uint32_t size) {
  return gdb_transfer(addr, data, size, false);
}

uint32_t HostCore::gdb_write(uint32_t addr, const uint8_t* data, uint32_t size) {
  // transport_dbg takes a non-const data pointer; a write only reads it.
  return gdb_transfer(addr, const_cast<uint8_t*>(data), size, true);
}

} // namespace host
