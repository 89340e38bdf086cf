#define SC_INCLUDE_DYNAMIC_PROCESSES
#include "models/host/host_core.h"
#include "models/host/host_core_loop.h"

#include "models/cpu/csr_numbers.h"
#include "models/cpu/trap.h"
#include "tlm/log.h"

#include <fmt/format.h>

#include <algorithm>
#include <csignal>
#include <cstdio>

namespace host {

namespace {

constexpr unsigned PAGE_BITS = 12;
constexpr uint32_t PAGE_SIZE = 1u << PAGE_BITS;
constexpr size_t PAGES = size_t{1} << (32 - PAGE_BITS);
constexpr uint64_t HTIF_SYS_WRITE = 64;

std::unique_ptr<vp::StatGroup> make_group(vp::StatGroup* parent, const std::string& name) {
  return parent ? std::make_unique<vp::StatGroup>(*parent, name)
                : std::make_unique<vp::StatGroup>(name);
}

const char* response_name(tlm::tlm_response_status s) {
  switch (s) {
  case tlm::TLM_ADDRESS_ERROR_RESPONSE:
    return "address error (unmapped)";
  case tlm::TLM_COMMAND_ERROR_RESPONSE:
    return "command error";
  case tlm::TLM_BURST_ERROR_RESPONSE:
    return "burst error";
  case tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE:
    return "byte-enable error";
  case tlm::TLM_GENERIC_ERROR_RESPONSE:
    return "generic error";
  case tlm::TLM_INCOMPLETE_RESPONSE:
    return "incomplete (no target answered)";
  default:
    return "error";
  }
}

} // namespace

HostCore::Params HostCore::Params::from_config(vp::Config& config, const sc_core::sc_time& cycle) {
  Params p;
  p.clock_period = cycle;
  const double quantum_ns = config.get<double>(
      "host.quantum_ns", p.quantum.to_seconds() * 1e9,
      "host core temporal-decoupling quantum in ns (functional mode runs this many ns of "
      "instructions between synchronisations)");
  if (!(quantum_ns > 0))
    throw vp::ConfigError(fmt::format("host.quantum_ns = {}: must be positive", quantum_ns));
  p.quantum = sc_core::sc_time(quantum_ns, sc_core::SC_NS);
  p.max_instructions = config.get<uint64_t>(
      "host.max_instructions", p.max_instructions,
      "stop the run with a runaway fault after this many host-core instructions (0: no limit)");
  p.max_repeated_traps = config.get<uint32_t>(
      "host.max_repeated_traps", p.max_repeated_traps,
      "stop the run with a runaway fault when the same exception (mcause) at the same pc is "
      "taken this many times in a row with no mret between them (0: never)");
  p.trace_path = config.get<std::string>(
      "host.trace", p.trace_path,
      "file that receives one line per instruction the host core retires (index, pc, word, "
      "disassembly, register and memory written) and per trap, interrupt and limit stop; "
      "empty: none");
  p.gdb = GdbStub::Params::from_config(config);
  return p;
}

HostCore::HostCore(const sc_core::sc_module_name& name, const Params& params,
                   vp::StatGroup* stats_parent)
    : sc_module(name), m_params(params),
      m_dcache(params.code_base, params.code_size,
               [this](uint32_t a, uint32_t& w) { return fetch_word(a, w); }),
      m_dmi_read(static_cast<uintptr_t*>(std::calloc(PAGES, sizeof(uintptr_t)))),
      m_dmi_write(static_cast<uintptr_t*>(std::calloc(PAGES, sizeof(uintptr_t)))),
      m_dmi_tried(PAGES, 0), m_stats(make_group(stats_parent, std::string(basename()))),
      m_stat_instructions(m_stats->counter("instructions", "count", "instructions retired")),
      m_stat_traps(m_stats->counter("traps", "count", "exceptions taken by a handler")),
      m_stat_interrupts(m_stats->counter("interrupts", "count", "interrupts taken")),
      m_stat_sleep_cycles(m_stats->counter("sleep_cycles", "cycles",
                                           "cycles spent in wfi waiting for an interrupt")),
      m_stat_mmio(m_stats->counter("bus_accesses", "count",
                                   "loads and stores through b_transport (MMIO, no DMI)")),
      m_stat_grug_trav(
          m_stats->counter("grug_trav", "count", "grug.trav instructions sent to the GrUG unit")),
      bus("bus"), grug_port("grug_port") {
  if (!m_dmi_read || !m_dmi_write)
    throw std::bad_alloc();
  if (params.clock_period == sc_core::SC_ZERO_TIME)
    throw std::invalid_argument(
        fmt::format("{}: clock period must be positive", name.operator const char*()));
  m_quantum_insns = std::max<uint64_t>(1, params.quantum / params.clock_period);
  m_qk.set_global_quantum(params.quantum);
  m_qk.reset();
  m_stats->formula("cycles", "cycles", "mcycle: one per instruction plus wfi sleep",
                   [this] { return static_cast<double>(m_hart.cycle()); });
  m_hart.reset(params.code_base, params.hart_id);
  if (!params.trace_path.empty())
    m_trace = vp::open_output_file("host.trace", params.trace_path, this->name(), 1 << 20);
  bus.register_invalidate_direct_mem_ptr(this, &HostCore::invalidate_direct_mem_ptr);
  if (params.gdb.port != 0)
    m_gdb =
        std::make_unique<GdbStub>(this->name(), params.gdb, static_cast<GdbStub::Target&>(*this));
  SC_HAS_PROCESS(HostCore);
  SC_THREAD(run);
}

std::string HostCore::core_name() const {
  return fmt::format("host hart {}", m_params.hart_id);
}

void HostCore::reset(uint32_t pc) {
  m_hart.reset(pc, m_params.hart_id);
  m_dcache.clear();
  m_stop = Stop::RUNNING;
  m_fault.reset();
  m_exit_code = 0;
  m_exit_requested = false;
  m_repeated_traps = 0;
  m_ray = grug::RayRegisters{};
}

void HostCore::load(std::shared_ptr<const cpu::ElfImage> elf) {
  m_elf = std::move(elf);
  m_elf->write_segments([this](uint32_t addr, const uint8_t* data, uint32_t size) {
    tlm::tlm_generic_payload tx;
    tx.set_command(tlm::TLM_WRITE_COMMAND);
    tx.set_address(addr);
    tx.set_data_ptr(const_cast<uint8_t*>(data));
    tx.set_data_length(size);
    tx.set_streaming_width(size);
    tx.set_byte_enable_ptr(nullptr);
    tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    if (bus->transport_dbg(tx) != size)
      throw cpu::ElfError(fmt::format("{}: cannot write 0x{:x} bytes at 0x{:08x}: the bus did not "
                                      "accept them (no memory there?)",
                                      m_elf->name(), size, addr));
  });
  m_tohost = m_elf->symbol_address("tohost").value_or(0xfffffff0u);
  m_fromhost = m_elf->symbol_address("fromhost").value_or(0);
  reset(m_elf->entry());
}

void HostCore::set_irq(bool level) {
  if (level)
    m_hart.mip |= cpu::irq::MEI;
  else
    m_hart.mip &= ~cpu::irq::MEI;
  m_irq_event.notify(sc_core::SC_ZERO_TIME);
}

void HostCore::irq_changed() {
  set_irq(irq_in->read());
}

void HostCore::request_exit(int code) {
  m_exit_code = code;
  m_exit_requested = true;
  stop(Stop::EXIT);
}

void HostCore::stop(Stop why) {
  if (m_stop == Stop::RUNNING)
    m_stop = why;
}

void HostCore::fault(cpu::Exception cause, uint32_t tval, std::string detail) {
  uint32_t word = 0;
  const bool have = (m_hart.pc & 3) == 0 && fetch_word(m_hart.pc, word);
  m_fault = cpu::make_fault_report(core_name(), m_hart, cause, tval, have ? &word : nullptr,
                                   m_elf.get(), std::move(detail));
  vp::log_error(name(), "{}", m_fault->to_string());
  stop(Stop::FAULT);
}

// Memory --------------------------------------------------------------------------------

bool HostCore::try_dmi(uint32_t addr) {
  const uint32_t page = addr >> PAGE_BITS;
  if (m_dmi_tried[page])
    return false;
  m_dmi_tried[page] = 1;
  tlm::tlm_generic_payload tx;
  tx.set_command(tlm::TLM_READ_COMMAND);
  tx.set_address(addr);
  tlm::tlm_dmi dmi;
  if (!bus->get_direct_mem_ptr(tx, dmi))
    return false;
  // Map every 4 KiB page the grant covers completely.
  const uint64_t start = dmi.get_start_address(), end = dmi.get_end_address();
  const uint64_t first = (start + PAGE_SIZE - 1) >> PAGE_BITS;
  const uint64_t last = ((end + 1) >> PAGE_BITS); // exclusive
  bool mapped = false;
  for (uint64_t p = first; p < last && p < PAGES; ++p) {
    // Host address of guest address a in this grant: ptr + (a - start) == base + a.
    const uintptr_t base = reinterpret_cast<uintptr_t>(dmi.get_dmi_ptr()) - start;
    if (dmi.is_read_allowed())
      m_dmi_read[p] = base;
    if (dmi.is_write_allowed())
      m_dmi_write[p] = base;
    m_dmi_tried[p] = 1;
    mapped |= p == page;
  }
  return mapped;
}

void HostCore::invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end) {
  for (uint64_t p = start >> PAGE_BITS; p <= (end >> PAGE_BITS) && p < PAGES; ++p) {
    m_dmi_read[p] = 0;
    m_dmi_write[p] = 0;
    m_dmi_tried[p] = 0;
  }
}

bool HostCore::fetch_word(uint32_t addr, uint32_t& word) {
  if (!m_dmi_read[addr >> PAGE_BITS])
    try_dmi(addr);
  if (const uintptr_t base = m_dmi_read[addr >> PAGE_BITS]) {
    std::memcpy(&word, reinterpret_cast<const void*>(base + addr), 4);
    return true;
  }
  tlm::tlm_generic_payload tx;
  tx.set_command(tlm::TLM_READ_COMMAND);
  tx.set_address(addr);
  tx.set_data_ptr(reinterpret_cast<uint8_t*>(&word));
  tx.set_data_length(4);
  tx.set_streaming_width(4);
  tx.set_byte_enable_ptr(nullptr);
  return bus->transport_dbg(tx) == 4;
}

cpu::MemStatus HostCore::slow_access(uint32_t addr, void* data, unsigned size, bool is_write) {
  if (try_dmi(addr)) {
    Mem mem{*this, m_dmi_read.get(), m_dmi_write.get()};
    if ((is_write ? m_dmi_write : m_dmi_read)[addr >> PAGE_BITS]) {
      switch (size) {
      case 1:
        return is_write ? mem.store(addr, *static_cast<uint8_t*>(data))
                        : mem.load(addr, *static_cast<uint8_t*>(data));
      case 2:
        return is_write ? mem.store(addr, *static_cast<uint16_t*>(data))
                        : mem.load(addr, *static_cast<uint16_t*>(data));
      default:
        return is_write ? mem.store(addr, *static_cast<uint32_t*>(data))
                        : mem.load(addr, *static_cast<uint32_t*>(data));
      }
    }
  }
  // b_transport at the core's current local time: first account the block so far.
  // (No CSR write precedes this access in the block: CSR writes end a block.)
  const uint64_t done = m_hart.instret - m_block_start;
  m_qk.inc(static_cast<double>(done) * m_params.clock_period);
  m_accounted += done;
  m_block_start = m_hart.instret;
  tlm::tlm_generic_payload tx;
  tx.set_command(is_write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
  tx.set_address(addr);
  tx.set_data_ptr(static_cast<uint8_t*>(data));
  tx.set_data_length(size);
  tx.set_streaming_width(size);
  tx.set_byte_enable_ptr(nullptr);
  tx.set_dmi_allowed(false);
  tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
  sc_core::sc_time delay = m_qk.get_local_time();
  bus->b_transport(tx, delay);
  m_qk.set(delay);
  ++m_stat_mmio;
  if (tx.get_response_status() != tlm::TLM_OK_RESPONSE) {
    m_bus_error = fmt::format("bus {} of {} bytes at 0x{:08x}: {}", is_write ? "write" : "read",
                              size, addr, response_name(tx.get_response_status()));
    return cpu::MemStatus::FAULT;
  }
  if (is_write) {
    m_dcache.on_store(addr, size);
    // The HTIF words are watched on this path too (timed mode has no DMI).
    if (addr - m_tohost < 8)
      return tohost_written();
  }
  return cpu::MemStatus::OK_SYNC;
}

cpu::MemStatus HostCore::tohost_written() {
  uint32_t value = 0;
  if (!fetch_word(m_tohost, value) || value == 0)
    return cpu::MemStatus::OK_SYNC;
  if (value & 1) {
    m_exit_code = static_cast<int>(value >> 1);
    stop(Stop::EXIT);
    return cpu::MemStatus::OK_SYNC;
  }
  // HTIF syscall proxy: value points at {which, arg0, arg1, arg2, ...} (8-byte words).
  uint32_t magic[8] = {};
  for (unsigned i = 0; i < 8; ++i)
    fetch_word(value + 4 * i, magic[i]);
  uint64_t ret = static_cast<uint64_t>(-38); // -ENOSYS
  if (magic[0] == HTIF_SYS_WRITE && (magic[2] == 1 || magic[2] == 2)) {
    std::string text;
    for (uint32_t i = 0; i < magic[6]; ++i) {
      uint32_t w = 0;
      const uint32_t a = magic[4] + i;
      if (!fetch_word(a & ~3u, w))
        break;
      text += static_cast<char>(w >> (8 * (a & 3)));
    }
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
    ret = text.size();
  } else {
    vp::log_warning(name(), "HTIF syscall {} at 0x{:08x} is not supported", magic[0], value);
  }
  Mem mem{*this, m_dmi_read.get(), m_dmi_write.get()};
  const uint32_t saved_tohost = m_tohost;
  m_tohost = 0xfffffff0u; // the writes below must not re-trigger
  mem.store(value, static_cast<uint32_t>(ret));
  mem.store(value + 4, static_cast<uint32_t>(ret >> 32));
  mem.store(saved_tohost, 0u);
  if (m_fromhost)
    mem.store(m_fromhost, 1u);
  m_tohost = saved_tohost;
  return cpu::MemStatus::OK_SYNC;
}

// Execution -----------------------------------------------------------------------------

// The untraced loop; the traced one is in host_core_trace.cpp (host_core_loop.h).
template cpu::ExecResult HostCore::execute_loop<false>(uint64_t budget, uint64_t& executed);

void HostCore::handle_trap(const cpu::ExecResult& r) {
  // Every exception is taken (also inside a handler, before its mret), except with no handler
  // at all and the same one repeating at one pc with no mret between: that cannot progress.
  const uint32_t cause = static_cast<uint32_t>(r.cause);
  const bool repeat = m_hart.in_trap && m_hart.pc == m_last_trap_pc && cause == m_last_trap_cause;
  m_repeated_traps = repeat ? m_repeated_traps + 1 : 1;
  m_last_trap_pc = m_hart.pc;
  m_last_trap_cause = cause;
  const bool runaway =
      m_params.max_repeated_traps != 0 && m_repeated_traps >= m_params.max_repeated_traps;
  const bool unhandled = cpu::exception_unhandled(m_hart) || runaway;
  if (m_trace) {
    const std::string taken = unhandled ? std::string("not handled: the run stops")
                                        : fmt::format("handler 0x{:08x}", m_hart.mtvec & ~3u);
    fmt::print(m_trace.get(), "# trap at 0x{:08x}: {} (mcause {}), tval 0x{:08x}; {}\n", m_hart.pc,
               cpu::exception_name(r.cause), cause, r.tval, taken);
  }
  if (r.cause == cpu::Exception::LOAD_ACCESS || r.cause == cpu::Exception::STORE_ACCESS ||
      r.cause == cpu::Exception::INSN_ACCESS) {
    if (m_bus_error.empty())
      m_bus_error = fmt::format("no memory at 0x{:08x}", r.tval);
  }
  if (unhandled) {
    std::string detail =
        m_hart.mtvec == 0
            ? std::string("no trap handler (mtvec = 0)")
            : fmt::format("runaway: the same trap (mcause {}) at this pc taken {} times in a row "
                          "with no mret between them (host.max_repeated_traps); mtvec 0x{:08x}",
                          cause, m_repeated_traps, m_hart.mtvec);
    if (!m_bus_error.empty())
      detail += "; " + m_bus_error;
    fault(r.cause, r.tval, detail);
  } else {
    ++m_stat_traps;
    cpu::enter_trap(m_hart, cause, r.tval);
  }
  m_bus_error.clear();
}

void HostCore::execute_accel() {
  const uint32_t raw = m_dcache.lookup(m_hart.pc)->raw;
  const grug::DecodedInsn insn = grug::decode_insn(raw);
  if (grug_port.size() == 0 || insn.kind == grug::InsnKind::ILLEGAL) {
    handle_trap({m_hart.pc, cpu::Event::TRAP, cpu::Exception::ILLEGAL_INSN, raw});
    return;
  }
  sc_core::sc_time done = m_qk.get_local_time() + m_params.clock_period; // CPI 1
  if (insn.kind == grug::InsnKind::TRAV) {
    // One lane; the hart waits for the result (loosely timed: the unit's latency included).
    m_trav_request.active_mask = 1;
    m_trav_request.lane_count = 1;
    m_trav_request.source = m_params.accel_source;
    m_trav_request.ray[0] = m_ray;
    std::memcpy(&m_trav_request.tmin[0], &m_hart.f[insn.rs1], sizeof(float));
    sc_core::sc_time delay = m_qk.get_local_time();
    grug_port->trav(m_trav_request, m_trav_response, delay);
    ++m_stat_grug_trav;
    m_hart.x[insn.rd == 0 ? cpu::X_SINK : insn.rd] = m_trav_response.group[0];
    if (delay > done) {
      m_hart.cycle_offset += static_cast<uint64_t>((delay - done) / m_params.clock_period + 0.5);
      done = delay;
    }
  } else {
    grug::execute_set_ray(insn, m_hart.f, m_ray);
  }
  m_qk.set(done);
  ++m_hart.instret;
  ++m_executed;
  ++m_stat_instructions;
  if (m_trace) {
    fmt::print(m_trace.get(), "{:>8} 0x{:08x} (0x{:08x}) {}", m_executed, m_hart.pc, raw,
               grug::disassemble_insn(raw));
    if (insn.kind == grug::InsnKind::TRAV && insn.rd != 0)
      fmt::print(m_trace.get(), "  {} <- 0x{:08x}", cpu::x_reg_name(insn.rd), m_hart.x[insn.rd]);
    std::fputc('\n', m_trace.get());
  }
  m_hart.pc += 4;
}

void HostCore::run() {
  if (irq_in.size() > 0) {
    sc_core::sc_spawn_options opts;
    opts.spawn_method();
    opts.set_sensitivity(&irq_in->value_changed_event());
    opts.dont_initialize();
    sc_core::sc_spawn([this] { irq_changed(); }, sc_core::sc_gen_unique_name("irq"), &opts);
  }
  if (m_gdb && m_gdb->params().wait && m_stop == Stop::RUNNING) {
    // gdb.wait: the debugger gets the hart before its first instruction.
    m_gdb->wait_for_debugger();
    debug_stop(SIGTRAP);
  }
  while (m_stop == Stop::RUNNING) {
    if (const uint32_t cause = cpu::pending_interrupt(m_hart)) {
      ++m_stat_interrupts;
      const uint32_t at = m_hart.pc;
      cpu::enter_trap(m_hart, cause, 0);
      if (m_trace)
        fmt::print(m_trace.get(), "# interrupt at 0x{:08x}: mcause 0x{:08x}; handler 0x{:08x}\n",
                   at, cause, m_hart.pc);
    }
    uint64_t budget = m_quantum_insns;
    if (m_params.max_instructions) {
      if (m_executed >= m_params.max_instructions) {
        uint32_t word = 0;
        const bool have = (m_hart.pc & 3) == 0 && fetch_word(m_hart.pc, word);
        m_fault = cpu::make_fault_report(
            core_name(), m_hart, cpu::Exception::INSN_ACCESS, 0, have ? &word : nullptr,
            m_elf.get(), fmt::format("runaway: {} instructions executed", m_executed));
        m_fault->kind = "instruction limit reached";
        vp::log_error(name(), "{}", m_fault->to_string());
        if (m_trace)
          fmt::print(m_trace.get(), "# instruction limit reached at 0x{:08x}: the run stops\n",
                     m_hart.pc);
        m_stop = Stop::LIMIT;
        break;
      }
      budget = std::min(budget, m_params.max_instructions - m_executed);
    }
    cpu::ExecResult r;
    if (m_hart.pc & 3) {
      r = {m_hart.pc, cpu::Event::TRAP, cpu::Exception::INSN_MISALIGNED, m_hart.pc};
      handle_trap(r);
      continue;
    }
    m_block_start = m_hart.instret;
    m_accounted = 0;
    uint64_t n = 0;
    // One predictable branch per block: without gdb.port the stub is never looked at.
    if (__builtin_expect(m_gdb != nullptr, 0))
      r = execute_debug(budget, n);
    else
      r = execute(budget, n);
    m_executed += n;
    m_stat_instructions += n;
    m_qk.inc(static_cast<double>(n - m_accounted) * m_params.clock_period);
    switch (r.event) {
    case cpu::Event::TRAP:
      handle_trap(r);
      break;
    case cpu::Event::ACCEL:
      execute_accel();
      break;
    case cpu::Event::WFI: {
      // With no interrupt enabled in mie nothing could ever wake the hart: wfi is a nop.
      if (m_hart.mie == 0)
        break;
      m_qk.sync();
      const sc_core::sc_time start = sc_core::sc_time_stamp();
      if (m_gdb)
        debug_wfi();
      else
        while (!(m_hart.mip & m_hart.mie) && m_stop == Stop::RUNNING)
          wait(m_irq_event);
      const uint64_t slept = (sc_core::sc_time_stamp() - start) / m_params.clock_period;
      m_hart.cycle_offset += slept;
      m_stat_sleep_cycles += slept;
      break;
    }
    default:
      break;
    }
    if (m_stop != Stop::RUNNING)
      break;
    if (r.event == cpu::Event::SYNC || m_qk.need_sync())
      m_qk.sync();
    if (m_gdb)
      debug_after_block(r, n);
  }
  // The debugger hears of the end first: after a sim-control exit the requester has stopped
  // the simulation already, and the sync below does not return.
  if (m_gdb)
    debug_end();
  m_qk.sync();
  // An exit requested from outside (sim-control) is ended by its requester.
  if (!m_exit_requested)
    sc_core::sc_stop();
}

} // namespace host
