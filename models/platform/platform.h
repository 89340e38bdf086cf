#pragma once
/// The platform: the one place that instantiates the blocks, wires them and owns the memory
/// map (firmware/include/platform_map.h). Built from a vp::Config: every block declares its
/// own keys; the platform adds clock.period_ns, platform.mode, the trace (trace.*) and the
/// register-access log (log.registers, log.registers_file; docs/trace.md).
///
///   host core ---+                      +-- sim-control, UART, irq controller (MMIO)
///   SIMT cluster +-- bus (vp::Router) --+-- SIMT launch and GrUG registers (MMIO)
///   GrUG fetch --+                      +-- global memory (vp::Memory) at PLATFORM_DRAM_BASE
/// The SIMT cluster's custom-0 instructions go to the GrUG unit. Interrupts: SIMT completion
/// and GrUG errors -> irq controller -> host core mip.MEIP. EXIT and HTIF tohost end the run.
/// Traffic generators (traffic.generators) are further initiators on the bus.

#include "models/cpu/elf_image.h"
#include "models/grug/grug_unit.h"
#include "models/host/host_core.h"
#include "models/platform/irq_controller.h"
#include "models/platform/sim_control.h"
#include "models/platform/simt_gdb_threads.h"
#include "models/platform/uart.h"
#include "models/simt/simt_device.h"
#include "tlm/config.h"
#include "tlm/memory.h"
#include "tlm/register_log.h"
#include "tlm/router.h"
#include "tlm/stats.h"
#include "tlm/trace.h"
#include "tlm/traffic_generator.h"

#include <systemc>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace platform {

struct PlatformParams {
  sc_core::sc_time cycle = sc_core::sc_time(1, sc_core::SC_NS);
  bool timed = false;     ///< timed: bus and memory contention; functional: DMI, no delays
  std::string trace_file; ///< Perfetto JSON transaction trace (gzip when ".gz"); empty: off
  vp::Trace::Filter trace_filter;
  /// Sources in the trace (trace.sources).
  bool trace_bus = true, trace_memory = true, trace_grug = true, trace_simt = true;
  uint64_t trace_simt_stall_cycles = 32;
  /// Blocks whose register accesses are logged (log.registers): sim_control, uart,
  /// irq_controller, simt, grug.
  std::vector<std::string> log_registers;
  std::string log_registers_file; ///< empty: registers.log in the command's output folder

  /// Declares and reads clock.period_ns, platform.mode, trace.* and log.registers*.
  static PlatformParams from_config(vp::Config& config);
};

/// The blocks with registers, as log.registers names them.
const std::vector<std::string>& register_blocks();

/// The traffic generators of `traffic.generators` (a comma-separated list of names), each
/// from its `traffic.<name>.*` keys; by default a 64 MiB window at the top of global memory.
std::vector<std::pair<std::string, vp::TrafficGenerator::Params>>
traffic_from_config(vp::Config& config, const sc_core::sc_time& cycle);

class Platform : public sc_core::sc_module {
private:
  PlatformParams m_params;
  std::unique_ptr<vp::Trace> m_trace;
  std::unique_ptr<vp::RegisterLog> m_register_log;
  sc_core::sc_signal<bool, sc_core::SC_MANY_WRITERS> m_grug_irq{"grug_irq"};
  sc_core::sc_signal<bool> m_simt_irq{"simt_irq"};
  std::vector<std::unique_ptr<vp::TrafficGenerator>> m_traffic;

  /// Throws vp::ConfigError when a traffic generator that writes has its window over
  /// [address, address + size), the memory of `name`.
  void check_traffic_window(const std::string& name, uint64_t address, uint64_t size) const;

public:
  vp::Router bus;
  vp::Memory dram;
  SimControl sim_control;
  Uart uart;
  IrqController irq_controller;
  grug::GrugUnit grug;
  const simt::SimtDeviceParams simt_params;
  simt::SimtDevice simt;
  host::HostCore host;

private:
  SimtGdbThreads m_gdb_threads; // the SIMT warps as threads of the host core's GDB stub

public:
  /// Builds and wires every block from `config`; their stats go under `stats`. Throws
  /// vp::ConfigError for a bad key or value, std::invalid_argument for an inconsistent map.
  /// `output_dir` is the command's output folder (created when a log is written there by
  /// default), or empty when it has none: then log.registers needs log.registers_file.
  Platform(const sc_core::sc_module_name& name, vp::Config& config, vp::StatGroup& stats,
           const std::string& output_dir = {});

  /// Loads `elf` into global memory over the bus and resets the host core at its entry; the
  /// SIMT cluster analyses the same image for the kernels the host program launches.
  /// Throws cpu::ElfError when a segment lies outside global memory, vp::ConfigError when a
  /// writing traffic generator covers one.
  void load_host_program(std::shared_ptr<const cpu::ElfImage> elf);
  /// Copies `size` bytes to global memory at bus address `address` and labels the range
  /// `name` for the per-region byte statistics; with `data` null the range stays zero (as
  /// after reset) and is only labelled. Throws std::out_of_range outside memory, and
  /// vp::ConfigError when a traffic generator that writes has its window over the range.
  void load_region(const std::string& name, uint64_t address, const void* data, uint64_t size);
  /// As above with `data` (its size() bytes) shared, not copied (vp::Memory::share): global
  /// memory reads the caller's bytes until the simulation writes them.
  void load_region(const std::string& name, uint64_t address,
                   const std::shared_ptr<const std::vector<uint8_t>>& data);

  const PlatformParams& params() const { return m_params; }
  /// The Perfetto trace, or nullptr when the run writes none.
  vp::Trace* trace() { return m_trace.get(); }
  using sc_core::sc_module::trace; // sc_object's VCD tracing, not hidden by the one above
  /// The register-access log, or nullptr when log.registers is empty.
  vp::RegisterLog* register_log() { return m_register_log.get(); }
  const std::vector<std::unique_ptr<vp::TrafficGenerator>>& traffic() const { return m_traffic; }
};

} // namespace platform
