#pragma once
/// The host core: one RV32IMF hart on the bus, running the shared ISA model (models/cpu).
/// Functional mode: loosely timed with a quantum keeper, CPI 1, memory through DMI pointers
/// (acquired lazily per page), b_transport for MMIO and regions without DMI; every MMIO
/// access synchronises. Stops (and calls sc_stop()) on an HTIF tohost exit, an unhandled fault
/// and at the instruction limit; request_exit() (the platform's sim-control) stops it too.
/// With gdb.port set it serves a GDB remote stub (gdb_stub.h) between instruction blocks.

#include "models/cpu/decode_cache.h"
#include "models/cpu/elf_image.h"
#include "models/cpu/exec.h"
#include "models/cpu/fault_report.h"
#include "models/cpu/hart_state.h"
#include "models/grug/trav_if.h"
#include "models/grug_core/grug_isa.h"
#include "models/host/gdb_stub.h"
#include "tlm/config.h"
#include "tlm/output_file.h"
#include "tlm/stats.h"

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/tlm_quantumkeeper.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace host {

class HostCore : public sc_core::sc_module, private GdbStub::Target {
public:
  struct Params {
    uint32_t hart_id = 0;
    /// Source id of this core's grug.trav requests (the GrUG unit's per-core instances are
    /// chosen by it); the platform numbers it after the SIMT cores.
    uint32_t accel_source = 0;
    sc_core::sc_time clock_period = sc_core::sc_time(1, sc_core::SC_NS);
    sc_core::sc_time quantum = sc_core::sc_time(1, sc_core::SC_US);
    uint64_t max_instructions = 0; ///< 0: no limit; else a runaway fault when reached
    /// Runaway detector for traps that cannot make progress: the same exception (mcause) at
    /// the same pc taken this many times in a row with no mret between them is a runaway
    /// fault (host.max_repeated_traps); 0: never.
    uint32_t max_repeated_traps = 1000;
    uint32_t code_base = 0x80000000u; ///< range the predecode cache covers
    uint32_t code_size = 0x80000000u;
    /// Instruction trace: one line per retired instruction (cpu::trace_line()) and per trap,
    /// interrupt and instruction-limit stop; empty: none.
    std::string trace_path;
    /// The GDB remote stub (gdb.port 0: none).
    GdbStub::Params gdb;

    /// Declares and reads the host.* keys (quantum_ns, max_instructions, max_repeated_traps,
    /// trace) and the gdb.* keys; `cycle` is the platform clock.
    static Params from_config(vp::Config& config, const sc_core::sc_time& cycle);
  };
  /// KILLED: a debugger's kill request ended the run (fault_report() says so).
  enum class Stop { RUNNING, EXIT, FAULT, LIMIT, KILLED };

private:
  /// Memory seen by exec(): per-4-KiB-page DMI pointers, else the core's slow path.
  struct Mem {
    HostCore& core;
    const uintptr_t* rd;
    const uintptr_t* wr;
    template <typename T>
    cpu::MemStatus load(uint32_t a, T& v) {
      const uintptr_t base = rd[a >> 12];
      if (__builtin_expect(base != 0, 1)) {
        std::memcpy(&v, reinterpret_cast<const void*>(base + a), sizeof(T));
        return cpu::MemStatus::OK;
      }
      return core.slow_access(a, &v, sizeof(T), false);
    }
    template <typename T>
    cpu::MemStatus store(uint32_t a, T v) {
      const uintptr_t base = wr[a >> 12];
      if (__builtin_expect(base != 0, 1)) {
        std::memcpy(reinterpret_cast<void*>(base + a), &v, sizeof(T));
        core.m_dcache.on_store(a, sizeof(T));
        if (__builtin_expect(a - core.m_tohost < 8, 0))
          return core.tohost_written();
        return cpu::MemStatus::OK;
      }
      return core.slow_access(a, &v, sizeof(T), true);
    }
  };
  struct FreeDeleter {
    void operator()(uintptr_t* p) const { std::free(p); }
  };
  using PageTable = std::unique_ptr<uintptr_t[], FreeDeleter>;

  void run();
  /// The interpreter's hot loop: at most `budget` instructions; `executed` gets the count.
  cpu::ExecResult execute(uint64_t budget, uint64_t& executed) {
    return m_trace ? execute_loop<true>(budget, executed) : execute_loop<false>(budget, executed);
  }
  /// execute(); TRACE: each retired instruction is written to the trace.
  template <bool TRACE>
  cpu::ExecResult execute_loop(uint64_t budget, uint64_t& executed);
  /// execute() with a debugger's stub present: polls it, and while breakpoints, watchpoints or
  /// a step need it runs one instruction at a time and checks them (host_core_debug.cpp).
  cpu::ExecResult execute_debug(uint64_t budget, uint64_t& executed);
  /// After a block with the stub present: completes a step, reports a pending stop (after a
  /// quantum-keeper sync, so every process has caught up) and applies the debugger's answer.
  void debug_after_block(const cpu::ExecResult& r, uint64_t executed);
  /// Reports a stop with `signal` (after a quantum-keeper sync) and applies the answer.
  void debug_stop(int signal);
  /// The run has ended: tells the debugger (W for an exit; a fault or limit stops first so
  /// that it can be inspected, then X).
  void debug_end();
  /// wfi with the stub present: sleeps in slices, polling it, until an interrupt is pending;
  /// a stop meanwhile (Ctrl-C, a debugger attaching) is served and the sleep goes on.
  void debug_wfi();
  cpu::HartState& gdb_hart() override { return m_hart; }
  uint32_t gdb_read(uint32_t addr, uint8_t* data, uint32_t size) override;
  uint32_t gdb_write(uint32_t addr, const uint8_t* data, uint32_t size) override;
  /// gdb_read() and gdb_write(): debug transport through the bus, page by page.
  uint32_t gdb_transfer(uint32_t addr, uint8_t* data, uint32_t size, bool is_write);
  /// Writes the trace line of `d` retired at `pc` as the `n`-th instruction (trace on).
  void trace_retired(uint64_t n, const cpu::Decoded& d, uint32_t pc, uint32_t addr,
                     uint32_t stored);
  cpu::MemStatus slow_access(uint32_t addr, void* data, unsigned size, bool is_write);
  cpu::MemStatus tohost_written();
  bool try_dmi(uint32_t addr);
  bool fetch_word(uint32_t addr, uint32_t& word);
  void invalidate_direct_mem_ptr(sc_dt::uint64 start, sc_dt::uint64 end);
  void irq_changed();
  void handle_trap(const cpu::ExecResult& r);
  /// Executes the custom-0 word at pc on the accelerator port (illegal instruction if the
  /// port is unbound or the word is no GrUG instruction) and retires it.
  void execute_accel();
  void stop(Stop why);
  void fault(cpu::Exception cause, uint32_t tval, std::string detail);

  Params m_params;
  cpu::HartState m_hart;
  cpu::DecodeCache m_dcache;
  tlm_utils::tlm_quantumkeeper m_qk;
  PageTable m_dmi_read;
  PageTable m_dmi_write;
  std::vector<uint8_t> m_dmi_tried; // per page: DMI already requested
  uint64_t m_quantum_insns;
  uint64_t m_executed = 0;         // instructions retired (independent of minstret writes)
  uint64_t m_block_start = 0;      // minstret where the not yet accounted part of the block starts
  uint64_t m_accounted = 0;        // instructions of the current block already in m_qk
  uint32_t m_tohost = 0xfffffff0u; // outside any memory until an ELF names one
  uint32_t m_fromhost = 0;
  std::shared_ptr<const cpu::ElfImage> m_elf;
  sc_core::sc_event m_irq_event;
  std::string m_bus_error;
  // The runaway detector (Params::max_repeated_traps): pc and mcause of the last exception
  // taken, and how often in a row it was taken with no mret between.
  uint32_t m_last_trap_pc = 0;
  uint32_t m_last_trap_cause = 0;
  uint32_t m_repeated_traps = 0;
  Stop m_stop = Stop::RUNNING;
  int m_exit_code = 0;
  bool m_exit_requested = false; // request_exit() was called: the requester stops the simulation
  std::optional<cpu::FaultReport> m_fault;
  std::string m_console;            // HTIF SYS_write bytes of the current line
  grug::RayRegisters m_ray{};       // the hart's grug.seto/grug.setd state
  grug::TravRequest m_trav_request; // one-lane request of grug.trav
  grug::TravResponse m_trav_response;

  vp::OutputFile m_trace; // the instruction trace (nullptr: off)

  std::unique_ptr<GdbStub> m_gdb; // the debugger's stub (nullptr: gdb.port 0)
  int m_gdb_signal = 0;           // a stop to report after this block (SIGTRAP, SIGINT)
  bool m_gdb_step = false;        // the debugger asked for one instruction
  bool m_gdb_resumed = false;     // the next instruction's breakpoint is the one stopped at

  std::unique_ptr<vp::StatGroup> m_stats;
  vp::Counter& m_stat_instructions;
  vp::Counter& m_stat_traps;
  vp::Counter& m_stat_interrupts;
  vp::Counter& m_stat_sleep_cycles;
  vp::Counter& m_stat_mmio;
  vp::Counter& m_stat_grug_trav;

public:
  tlm_utils::simple_initiator_socket<HostCore> bus;
  /// Optional interrupt line (machine external interrupt, mip.MEIP); set_irq() is the same.
  sc_core::sc_port<sc_core::sc_signal_in_if<bool>, 1, sc_core::SC_ZERO_OR_MORE_BOUND> irq_in;
  /// Optional GrUG unit: grug.seto/setd/trav execute on it; unbound, custom-0 is illegal.
  sc_core::sc_port<grug::TravIf, 1, sc_core::SC_ZERO_OR_MORE_BOUND> grug_port;

  HostCore(const sc_core::sc_module_name& name, const Params& params,
           vp::StatGroup* stats_parent = nullptr);

  /// Copies `elf`'s segments into memory over the bus (debug transport or DMI), resets the
  /// hart at its entry point and learns its `tohost`/`fromhost` symbols.
  void load(std::shared_ptr<const cpu::ElfImage> elf);
  /// Level of the machine external interrupt line.
  void set_irq(bool level);
  /// The platform's sim-control register: stop issuing and exit with `code`. The caller
  /// ends the simulation (sc_stop); the core calls sc_stop() itself for every other stop.
  void request_exit(int code);
  void reset(uint32_t pc);

  Stop stop_reason() const { return m_stop; }
  int exit_code() const { return m_exit_code; }
  const std::optional<cpu::FaultReport>& fault_report() const { return m_fault; }
  uint64_t instructions() const { return m_executed; }
  cpu::HartState& hart() { return m_hart; }
  const grug::RayRegisters& ray_registers() const { return m_ray; }
  /// The GDB stub (nullptr without gdb.port).
  const GdbStub* gdb_stub() const { return m_gdb.get(); }
  /// Threads the stub offers the debugger besides this hart (ignored without a stub).
  void set_gdb_threads(GdbStub::Threads* threads) {
    if (m_gdb)
      m_gdb->set_threads(threads);
  }
  vp::StatGroup& stats() { return *m_stats; }
  std::string core_name() const;
};

} // namespace host
