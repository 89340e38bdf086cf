#pragma once
/// Flat host memory for SIMT runs without a bus: DRAM at 0x80000000 and the stack region,
/// both with DMI, everything else unmapped (access fault) but for one bus-error page.

#include "firmware/include/platform_map.h"
#include "models/cpu/elf_image.h"
#include "models/simt/global_memory.h"

#include <cstring>
#include <vector>

namespace simt::test {

class SimtTestMemory final : public GlobalMemory {
public:
  /// A page that answers every access with a bus error (not an unmapped address).
  static constexpr uint32_t BUS_ERROR_PAGE = 0x50000000u;

  /// `counts_traffic`: counts_traffic()'s answer (false: the cluster's direct path does not
  /// call account(), which counts nothing here anyway).
  SimtTestMemory(uint32_t dram_bytes, uint32_t stack_bytes, bool counts_traffic = true)
      : m_dram(dram_bytes, 0), m_stack(stack_bytes, 0), m_counts_traffic(counts_traffic) {}

  uint8_t* dmi_page(uint32_t page_addr) override { return locate(page_addr, 1u << PAGE_BITS); }
  bool counts_traffic() const override { return m_counts_traffic; }
  cpu::MemStatus access(uint32_t addr, void* data, unsigned size, bool is_write,
                        AccessError& error) override {
    uint8_t* p = locate(addr, size);
    if (!p) {
      error.bus_error = addr >> 12 == BUS_ERROR_PAGE >> 12;
      error.text = error.bus_error ? "slave error" : "unmapped address";
      return cpu::MemStatus::FAULT;
    }
    if (is_write)
      std::memcpy(p, data, size);
    else
      std::memcpy(data, p, size);
    return cpu::MemStatus::OK;
  }
  /// Writes `elf`'s segments.
  void load(const cpu::ElfImage& elf) {
    elf.write_segments(
        [this](uint32_t addr, const uint8_t* data, uint32_t size) { write(addr, data, size); });
  }
  /// Loader access to mapped bytes (no check: the range must be in DRAM or the stacks).
  void write(uint32_t addr, const void* data, uint32_t size) {
    std::memcpy(locate(addr, size), data, size);
  }
  uint32_t read32(uint32_t addr) {
    uint32_t v;
    std::memcpy(&v, locate(addr, 4), 4);
    return v;
  }
  void write32(uint32_t addr, uint32_t v) { write(addr, &v, 4); }

private:
  uint8_t* locate(uint32_t addr, uint32_t size) {
    if (addr >= PLATFORM_DRAM_BASE && addr - PLATFORM_DRAM_BASE + uint64_t{size} <= m_dram.size())
      return m_dram.data() + (addr - PLATFORM_DRAM_BASE);
    if (addr >= PLATFORM_SIMT_STACK_BASE &&
        addr - PLATFORM_SIMT_STACK_BASE + uint64_t{size} <= m_stack.size())
      return m_stack.data() + (addr - PLATFORM_SIMT_STACK_BASE);
    return nullptr;
  }
  std::vector<uint8_t> m_dram;
  std::vector<uint8_t> m_stack;
  bool m_counts_traffic;
};

} // namespace simt::test
