#pragma once
/// The host side of the SIMT cluster's launch registers, as an LT initiator on the bus (what
/// `grugsim kernel` runs instead of a host program): programs ENTRY_PC, ARG_PTR, THREAD_COUNT,
/// IRQ_ENABLE and CTRL.START like the host driver, sleeps until the completion interrupt,
/// reads STATUS, FAULT_INFO and FAULT_PC, then calls sc_stop().

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>

#include <cstdint>

namespace platform {

class Platform;

class KernelLauncher : public sc_core::sc_module {
public:
  struct Launch {
    uint32_t entry = 0;
    uint32_t arg = 0;
    uint32_t threads = 0;
  };
  struct Outcome {
    bool finished = false;
    uint32_t status = 0;
    uint32_t fault_info = 0;
    uint32_t fault_pc = 0;
    uint64_t cycles = 0; ///< START to the completion interrupt
  };

private:
  Platform& m_soc;
  Launch m_launch;
  Outcome m_outcome;

  /// One 4-byte access of the SIMT register at `offset`; throws std::runtime_error on an error
  /// response.
  uint32_t access(bool write, uint32_t offset, uint32_t value);
  uint32_t read(uint32_t offset) { return access(false, offset, 0); }
  void write(uint32_t offset, uint32_t value) { access(true, offset, value); }
  void run();

public:
  tlm_utils::simple_initiator_socket<KernelLauncher> bus; ///< bind to a bus initiator socket

  /// `soc` gives the SIMT completion interrupt (simt.irq[0]) and the clock.
  KernelLauncher(const sc_core::sc_module_name& name, Platform& soc, const Launch& launch);

  /// Valid once finished is set (the interrupt came).
  const Outcome& outcome() const { return m_outcome; }
};

} // namespace platform
