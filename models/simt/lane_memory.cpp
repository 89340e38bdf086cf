#include "models/simt/lane_memory.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>

namespace simt {

namespace {

/// memcpy of a lane access (1, 2 or 4 bytes) without a library call.
inline void copy_access(void* dst, const void* src, unsigned size) {
  if (size == 4)
    std::memcpy(dst, src, 4);
  else if (size == 2)
    std::memcpy(dst, src, 2);
  else
    std::memcpy(dst, src, size);
}

} // namespace

cpu::MemStatus GlobalMemory::transaction(uint32_t addr, uint8_t* data, const uint8_t* byte_enable,
                                         unsigned size, bool is_write, uint64_t cycle,
                                         uint64_t& done, AccessError& error) {
  done = cycle;
  for (unsigned off = 0; off < size;) {
    const uint32_t a = addr + off;
    unsigned n = (a & 3) == 0 && size - off >= 4 ? 4 : (a & 1) == 0 && size - off >= 2 ? 2 : 1;
    bool enabled = true;
    if (byte_enable && is_write) {
      n = 1;
      enabled = byte_enable[off] != 0;
    }
    if (enabled && access(a, data + off, n, is_write, error) != cpu::MemStatus::OK)
      return cpu::MemStatus::FAULT;
    off += n;
  }
  return cpu::MemStatus::OK;
}

LaneMemory::LaneMemory(const SimtParams& params, GlobalMemory& memory, cpu::DecodeCache& dcache)
    : m_memory(memory), m_dcache(dcache), m_stack_base(params.stack_base),
      m_stack_region(params.stack_region), m_stack_bytes(params.stack_bytes),
      m_stack_low(params.stack_region - params.stack_bytes), m_slots(params.thread_slots()),
      m_seg_shift(static_cast<unsigned>(__builtin_ctz(params.segment_bytes))),
      m_seg_bytes(params.segment_bytes),
      m_pages(size_t{1} << (32 - GlobalMemory::PAGE_BITS), nullptr),
      m_tried(size_t{1} << (32 - GlobalMemory::PAGE_BITS), 0),
      m_seg_data(size_t{MAX_SEGMENTS} * params.segment_bytes),
      m_seg_enable(size_t{MAX_SEGMENTS} * params.segment_bytes), m_seg_ok(MAX_SEGMENTS) {}

bool LaneMemory::fetch(uint32_t addr, uint32_t& word) {
  if (uint8_t* p = page(addr)) {
    std::memcpy(&word, p + (addr & PAGE_MASK), 4);
    return true;
  }
  return m_memory.fetch_word(addr, word);
}

void LaneMemory::invalidate() {
  std::fill(m_pages.begin(), m_pages.end(), nullptr);
  std::fill(m_tried.begin(), m_tried.end(), 0);
}

void LaneMemory::account_segments() {
  for (unsigned i = 0; i < m_seg_count; ++i) {
    const Segment& s = m_segs[i];
    if (m_is_store)
      m_memory.account((s.seg << m_seg_shift) + s.lo, s.hi - s.lo, false);
    else
      m_memory.account(s.seg << m_seg_shift, m_seg_bytes, true);
  }
}

cpu::MemStatus LaneMemory::bus_load(uint32_t paddr, void* data, unsigned size) {
  ++m_lane_accesses;
  Segment* s = find(paddr >> m_seg_shift);
  if (__builtin_expect(s != nullptr, 1)) {
    const auto i = static_cast<unsigned>(s - m_segs);
    if (__builtin_expect(m_seg_ok[i], 1)) {
      copy_access(data, &m_seg_data[size_t{i} * m_seg_bytes + (paddr & (m_seg_bytes - 1))], size);
      return cpu::MemStatus::OK;
    }
  }
  return bus_load_transaction(paddr, data, size, s);
}

cpu::MemStatus LaneMemory::bus_load_transaction(uint32_t paddr, void* data, unsigned size,
                                                Segment* s) {
  const uint32_t seg = paddr >> m_seg_shift;
  const uint32_t off = paddr & (m_seg_bytes - 1);
  if (!s) {
    // A new segment (at most one per lane: accesses are aligned and never cross one).
    const unsigned i = m_seg_count++;
    s = &m_segs[i];
    *s = {seg, off, off + size, 0};
    uint64_t done = 0;
    // A refused segment is retried below, which resets m_error first.
    m_seg_ok[i] =
        m_memory.transaction(seg << m_seg_shift, &m_seg_data[size_t{i} * m_seg_bytes], nullptr,
                             m_seg_bytes, false, m_cycle + i, done, m_error) == cpu::MemStatus::OK;
    if (m_seg_ok[i]) {
      m_done = std::max(m_done, done);
      copy_access(data, &m_seg_data[size_t{i} * m_seg_bytes + off], size);
      return cpu::MemStatus::OK;
    }
  }
  const auto i = static_cast<unsigned>(s - m_segs);
  m_error = AccessError{};
  uint64_t done = 0;
  if (m_memory.transaction(paddr, static_cast<uint8_t*>(data), nullptr, size, false, m_cycle + i,
                           done, m_error) != cpu::MemStatus::OK)
    return cpu::MemStatus::FAULT;
  m_done = std::max(m_done, done);
  return cpu::MemStatus::OK;
}

cpu::MemStatus LaneMemory::bus_store(uint32_t slot, uint32_t paddr, const void* data,
                                     unsigned size) {
  ++m_lane_accesses;
  const uint32_t seg = paddr >> m_seg_shift;
  const uint32_t off = paddr & (m_seg_bytes - 1);
  Segment* s = find(seg);
  if (!s) {
    s = &m_segs[m_seg_count++];
    *s = {seg, off, off + size, slot};
    std::memset(&m_seg_enable[size_t(s - m_segs) * m_seg_bytes], 0, m_seg_bytes);
  } else {
    s->lo = std::min(s->lo, off);
    s->hi = std::max(s->hi, off + size);
  }
  const size_t base = size_t(s - m_segs) * m_seg_bytes + off;
  copy_access(&m_seg_data[base], data, size);
  static constexpr uint8_t ENABLED[4] = {0xff, 0xff, 0xff, 0xff};
  copy_access(&m_seg_enable[base], ENABLED, size);
  return cpu::MemStatus::OK;
}

void LaneMemory::write_segments() {
  for (unsigned i = 0; i < m_seg_count; ++i) {
    const Segment& s = m_segs[i];
    const size_t base = size_t{i} * m_seg_bytes;
    const uint8_t* enable = &m_seg_enable[base + s.lo];
    const bool holes = std::memchr(enable, 0, s.hi - s.lo) != nullptr;
    uint64_t done = 0;
    m_error = AccessError{};
    const uint32_t addr = (s.seg << m_seg_shift) + s.lo;
    if (m_memory.transaction(addr, &m_seg_data[base + s.lo], holes ? enable : nullptr, s.hi - s.lo,
                             true, m_cycle + i, done, m_error) != cpu::MemStatus::OK) {
      m_store_failed = true;
      m_failed_slot = s.slot;
      return;
    }
    m_done = std::max(m_done, done);
    // Written: a store into decoded code re-decodes the words of the span (whole words).
    const uint32_t first = addr & ~3u, end = (addr + (s.hi - s.lo) + 3) & ~3u;
    m_dcache.on_store(first, end - first);
  }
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
