#pragma once
/// A minimal memory-and-MMIO target for `grugsim elf` and the host core's tests: DRAM at
/// 0x8000_0000 (DMI, lazily zeroed), the sim-control exit register at 0x1000_0000 and a
/// UART transmit register at 0x1000_1000. It stands in for models/platform (router, banked
/// memory, interrupt controller) until the platform wires the host core; same addresses.
///
/// Registers (the layout of models/platform/sim_control.rdl and uart.rdl): sim-control +0x0 ID
/// (reads 'SIMC'), +0x4 EXIT (write: exit with the written code); UART +0x0 TXDATA (write: low
/// byte to stdout and the log), +0x4 STATUS (read: bit 0 TX ready).

#include <systemc>
#include <tlm>
#include <tlm_utils/simple_target_socket.h>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

namespace host {

class MiniSoc : public sc_core::sc_module {
public:
  static constexpr uint64_t SIM_CONTROL_BASE = 0x10000000u;
  static constexpr uint64_t UART_BASE = 0x10001000u;
  static constexpr uint64_t DRAM_BASE = 0x80000000u;
  static constexpr uint64_t MMIO_SIZE = 0x1000u;

private:
  struct FreeDeleter {
    void operator()(uint8_t* p) const { std::free(p); }
  };
  void b_transport(tlm::tlm_generic_payload& tx, sc_core::sc_time& delay);
  unsigned transport_dbg(tlm::tlm_generic_payload& tx);
  bool get_direct_mem_ptr(tlm::tlm_generic_payload& tx, tlm::tlm_dmi& dmi);
  bool in_dram(uint64_t addr, uint64_t size) const;
  void mmio(tlm::tlm_generic_payload& tx);
  void uart_put(char c);

  uint64_t m_dram_size;
  std::unique_ptr<uint8_t, FreeDeleter> m_dram;
  std::string m_line;
  std::string m_uart_text;
  std::FILE* m_out;

public:
  tlm_utils::simple_target_socket<MiniSoc> socket;
  /// Called with the code written to sim-control EXIT.
  std::function<void(int)> on_exit;

  /// `dram_size` bytes of DRAM; UART bytes go to `out` (stdout by default).
  MiniSoc(const sc_core::sc_module_name& name, uint64_t dram_size, std::FILE* out = stdout);
  ~MiniSoc() override;
  /// Everything the UART printed so far, complete lines and the pending one.
  const std::string& uart_text() const { return m_uart_text; }
  uint8_t* dram() { return m_dram.get(); }
};

} // namespace host
