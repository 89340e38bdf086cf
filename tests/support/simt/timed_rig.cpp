#include "tests/support/simt/timed_rig.h"

#include "firmware/include/platform_map.h"
#include "models/simt/generated/simt_regs.h"

#include <fmt/format.h>

#include <stdexcept>
#include <string>

namespace simt::test {

namespace rdl = simt_regs;

TimedRig::TimedRig(const vp::Memory::Params& memory, const std::vector<SimtDeviceParams>& devices)
    : bus("bus", vp::Router::Params{}), mem("mem", memory) {
  bus.map("dram", PLATFORM_DRAM_BASE, mem.params().size, mem.in);
  host.out.bind(bus.initiator_socket("host"));
  for (size_t i = 0; i < devices.size(); ++i) {
    const std::string n = std::to_string(i);
    devs.push_back(std::make_unique<SimtDevice>(("simt" + n).c_str(), devices[i]));
    irqs.push_back(std::make_unique<sc_core::sc_signal<bool>>(("irq" + n).c_str()));
    bus.map("regs" + n, REGS + REGS_STRIDE * i, REGS_STRIDE, devs[i]->in);
    devs[i]->bus.bind(bus.initiator_socket("simt" + n));
    devs[i]->irq.bind(*irqs[i]);
  }
}

void TimedRig::load(const cpu::ElfImage& elf) {
  mem.reset();
  elf.write_segments([this](uint32_t a, const uint8_t* d, uint32_t n) { write(a, d, n); });
}

void TimedRig::write(uint32_t addr, const void* data, uint32_t size) {
  mem.write(addr - PLATFORM_DRAM_BASE, data, size);
}

uint32_t TimedRig::read32(uint32_t addr) {
  uint32_t v;
  mem.read(addr - PLATFORM_DRAM_BASE, &v, 4);
  return v;
}

void TimedRig::launch_and_wait(size_t i, uint32_t entry, uint32_t arg, uint32_t threads,
                               uint32_t irq_enable) {
  write_register(i, rdl::ENTRY_PC_OFFSET, entry);
  write_register(i, rdl::ARG_PTR_OFFSET, arg);
  write_register(i, rdl::THREAD_COUNT_OFFSET, threads);
  write_register(i, rdl::IRQ_ENABLE_OFFSET, irq_enable);
  write_register(i, rdl::CTRL_OFFSET, rdl::CTRL_START_MASK);
  if (!irqs[i]->read())
    sc_core::wait(irqs[i]->posedge_event());
}

uint32_t TimedRig::status(size_t i) {
  return read_register(i, rdl::STATUS_OFFSET);
}

void TimedRig::acknowledge(size_t i, uint32_t events) {
  write_register(i, rdl::IRQ_STATUS_OFFSET, events);
}

uint32_t TimedRig::read_register(size_t i, uint32_t offset) {
  const uint64_t addr = REGS + REGS_STRIDE * i + offset;
  uint32_t v = 0;
  if (host.read(addr, v) != tlm::TLM_OK_RESPONSE)
    throw std::runtime_error(fmt::format("timed rig: read at {:#x} failed", addr));
  return v;
}

void TimedRig::write_register(size_t i, uint32_t offset, uint32_t value) {
  const uint64_t addr = REGS + REGS_STRIDE * i + offset;
  if (host.write(addr, value) != tlm::TLM_OK_RESPONSE)
    throw std::runtime_error(fmt::format("timed rig: write at {:#x} failed", addr));
}

} // namespace simt::test
