#pragma once
/// A timed slice of the platform for SIMT kernels launched the way the host program launches
/// them: a vp::Router, the banked vp::Memory as DRAM at 0x80000000, SIMT devices with their
/// interrupt lines, and a host initiator that programs the devices' launch registers.

#include "models/cpu/elf_image.h"
#include "models/simt/simt_device.h"
#include "tests/support/register_initiator.h"
#include "tlm/memory.h"
#include "tlm/router.h"

#include <systemc>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace simt::test {

struct TimedRig {
  /// Device i's registers are on the bus at REGS + REGS_STRIDE * i.
  static constexpr uint32_t REGS = 0x10000000u;
  static constexpr uint32_t REGS_STRIDE = 0x1000u;

  vp::Router bus;
  vp::Memory mem; ///< "mem": DRAM, mem.params().size bytes
  std::vector<std::unique_ptr<SimtDevice>> devs;
  std::vector<std::unique_ptr<sc_core::sc_signal<bool>>> irqs;
  vp_test::RegisterInitiator host{"host"}; ///< its script runs the launches

  /// Devices "simt0", "simt1", ... with `devices[i]`, each with its interrupt "irq<i>".
  TimedRig(const vp::Memory::Params& memory, const std::vector<SimtDeviceParams>& devices);

  /// A fresh memory (vp::Memory::reset: no reservations, statistics zero) with `elf`'s segments.
  void load(const cpu::ElfImage& elf);
  /// Loader accesses at bus addresses in DRAM (no time, no statistics).
  void write(uint32_t addr, const void* data, uint32_t size);
  void write32(uint32_t addr, uint32_t value) { write(addr, &value, 4); }
  uint32_t read32(uint32_t addr);

  // From the host's script (they wait in its thread); a register access that fails throws
  // std::runtime_error.
  /// Launches `threads` threads at `entry` with ARG_PTR `arg` on device `i` (ENTRY_PC,
  /// ARG_PTR, THREAD_COUNT, IRQ_ENABLE = `irq_enable`, then CTRL.START) and sleeps until its
  /// interrupt is raised.
  void launch_and_wait(size_t i, uint32_t entry, uint32_t arg, uint32_t threads,
                       uint32_t irq_enable);
  /// Device `i`'s STATUS.
  uint32_t status(size_t i);
  /// Clears `events` in device `i`'s IRQ_STATUS (write 1 to clear).
  void acknowledge(size_t i, uint32_t events);

private:
  uint32_t read_register(size_t i, uint32_t offset);
  void write_register(size_t i, uint32_t offset, uint32_t value);
};

} // namespace simt::test
