#include "models/platform/kernel_launcher.h"

#include "firmware/include/platform_map.h"
#include "models/platform/platform.h"
#include "models/simt/generated/simt_regs.h"

#include <fmt/format.h>

#include <stdexcept>

namespace platform {

namespace rdl = simt::simt_regs;

KernelLauncher::KernelLauncher(const sc_core::sc_module_name& name, Platform& soc,
                               const Launch& launch)
    : sc_module(name), m_soc(soc), m_launch(launch), bus("bus") {
  SC_HAS_PROCESS(KernelLauncher);
  SC_THREAD(run);
}

uint32_t KernelLauncher::access(bool write, uint32_t offset, uint32_t value) {
  tlm::tlm_generic_payload tx;
  tx.set_command(write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
  tx.set_address(PLATFORM_SIMT_CONTROL_BASE + offset);
  tx.set_data_ptr(reinterpret_cast<unsigned char*>(&value));
  tx.set_data_length(4);
  tx.set_streaming_width(4);
  tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  bus->b_transport(tx, delay);
  if (tx.is_response_error())
    throw std::runtime_error(fmt::format("kernel launcher: {} of SIMT register {:#x}: {}",
                                         write ? "write" : "read", offset,
                                         tx.get_response_string()));
  wait(delay);
  return value;
}

void KernelLauncher::run() {
  const uint32_t id = read(rdl::ID_OFFSET);
  if (id != rdl::ID_RESET)
    throw std::runtime_error(fmt::format(
        "kernel launcher: SIMT ID register reads {:#010x}, expected {:#010x}", id, rdl::ID_RESET));
  write(rdl::ENTRY_PC_OFFSET, m_launch.entry);
  write(rdl::ARG_PTR_OFFSET, m_launch.arg);
  write(rdl::THREAD_COUNT_OFFSET, m_launch.threads);
  write(rdl::IRQ_STATUS_OFFSET, rdl::IRQ_STATUS_DONE_MASK | rdl::IRQ_STATUS_FAULT_MASK);
  write(rdl::IRQ_ENABLE_OFFSET, rdl::IRQ_ENABLE_DONE_MASK | rdl::IRQ_ENABLE_FAULT_MASK);
  write(rdl::CTRL_OFFSET, rdl::CTRL_START_MASK);
  const sc_core::sc_time start = sc_core::sc_time_stamp();
  // The device's completion line (DONE or FAULT enabled above).
  sc_core::sc_signal_inout_if<bool>& irq = *m_soc.simt.irq[0];
  while (!irq.read())
    wait(irq.posedge_event());
  const sc_core::sc_time end = sc_core::sc_time_stamp();
  m_outcome.status = read(rdl::STATUS_OFFSET);
  m_outcome.fault_info = read(rdl::FAULT_INFO_OFFSET);
  m_outcome.fault_pc = read(rdl::FAULT_PC_OFFSET);
  write(rdl::IRQ_STATUS_OFFSET, rdl::IRQ_STATUS_DONE_MASK | rdl::IRQ_STATUS_FAULT_MASK);
  m_outcome.cycles = static_cast<uint64_t>((end - start) / m_soc.params().cycle + 0.5);
  m_outcome.finished = true;
  sc_core::sc_stop();
}

} // namespace platform
