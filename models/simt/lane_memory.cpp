#include "models/simt/lane_memory.h"

#include <fmt/format.h>

#include <algorithm>

namespace simt {

LaneMemory::LaneMemory(const SimtParams& params, GlobalMemory& memory, cpu::DecodeCache& dcache)
    : m_memory(memory), m_dcache(dcache), m_stack_base(params.stack_base),
      m_stack_region(params.stack_region), m_stack_bytes(params.stack_bytes),
      m_stack_low(params.stack_region - params.stack_bytes), m_slots(params.thread_slots()),
      m_seg_shift(static_cast<unsigned>(__builtin_ctz(params.segment_bytes))),
      m_pages(size_t{1} << (32 - GlobalMemory::PAGE_BITS), nullptr),
      m_tried(size_t{1} << (32 - GlobalMemory::PAGE_BITS), 0) {}

bool LaneMemory::fetch(uint32_t addr, uint32_t& word) {
  if (uint8_t* p = page(addr)) {
    std::memcpy(&word, p + (addr & PAGE_MASK), 4);
    return true;
  }
  AccessError error;
  return m_memory.access(addr, &word, 4, false, error) == cpu::MemStatus::OK;
}

void LaneMemory::invalidate() {
  std::fill(m_pages.begin(), m_pages.end(), nullptr);
  std::fill(m_tried.begin(), m_tried.end(), 0);
}

cpu::MemStatus LaneMemory::slow(uint32_t addr, void* data, unsigned size, bool is_write) {
  m_error = AccessError{};
  const cpu::MemStatus st = m_memory.access(addr, data, size, is_write, m_error);
  return st == cpu::MemStatus::FAULT ? st : cpu::MemStatus::OK;
}

cpu::MemStatus LaneMemory::stack_fault(uint32_t slot, uint32_t vaddr) {
  m_error.bus_error = false;
  m_error.text =
      fmt::format("stack overflow: {:#010x} is {} bytes below the {}-byte stack of thread "
                  "slot {}",
                  vaddr, SIMT_STACK_VBASE + m_stack_low - vaddr, m_stack_bytes, slot);
  return cpu::MemStatus::FAULT;
}

} // namespace simt
