#pragma once
/// The lanes' memory path: per-lane stack translation (the private virtual stack range maps
/// lane-interleaved into local memory), the per-warp-instruction coalescer (one transaction
/// per distinct segment), DMI pages and the slow path, and decode-cache coherence on stores.

#include "firmware/include/simt.h"
#include "models/cpu/decode_cache.h"
#include "models/cpu/memory_if.h"
#include "models/simt/global_memory.h"
#include "models/simt/simt_params.h"

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace simt {

class LaneMemory {
public:
  LaneMemory(const SimtParams& params, GlobalMemory& memory, cpu::DecodeCache& dcache);

  /// Physical address of a thread slot's virtual address (identity outside the stack region);
  /// a thread's stack is the top stack_bytes of the region, word i of slot s at
  /// stack_base + (i * slots + s) * 4; false below it (stack overflow).
  bool translate(uint32_t slot, uint32_t vaddr, uint32_t& paddr) const {
    const uint32_t off = vaddr - SIMT_STACK_VBASE;
    if (off >= m_stack_region) {
      paddr = vaddr;
      return true;
    }
    if (off < m_stack_low)
      return false;
    const uint32_t o = off - m_stack_low;
    paddr = m_stack_base + (((o >> 2) * m_slots + slot) << 2) + (o & 3);
    return true;
  }

  /// The memory exec() sees for one lane of the current warp instruction.
  struct Lane {
    LaneMemory& m;
    uint32_t slot;
    template <typename T>
    cpu::MemStatus load(uint32_t a, T& v) {
      uint32_t p;
      if (!m.translate(slot, a, p))
        return m.stack_fault(slot, a);
      m.record(p);
      if (uint8_t* page = m.page(p)) {
        std::memcpy(&v, page + (p & PAGE_MASK), sizeof(T));
        return cpu::MemStatus::OK;
      }
      return m.slow(p, &v, sizeof(T), false);
    }
    template <typename T>
    cpu::MemStatus store(uint32_t a, T v) {
      uint32_t p;
      if (!m.translate(slot, a, p))
        return m.stack_fault(slot, a);
      m.record(p);
      m.m_dcache.on_store(p, sizeof(T));
      if (uint8_t* page = m.page(p)) {
        std::memcpy(page + (p & PAGE_MASK), &v, sizeof(T));
        return cpu::MemStatus::OK;
      }
      return m.slow(p, &v, sizeof(T), true);
    }
  };

  /// Starts a warp instruction: forgets the segments seen.
  void begin_insn() { m_seg_count = 0; }
  /// Ends it: returns the transactions the coalescer issues (distinct segments).
  unsigned end_insn() const { return m_seg_count; }
  /// Reads an instruction word for the decode cache (no translation, not coalesced).
  bool fetch(uint32_t addr, uint32_t& word);
  /// Why the last access failed.
  const std::string& error() const { return m_error.text; }
  bool bus_error() const { return m_error.bus_error; }
  /// Forgets every DMI page (after an invalidation).
  void invalidate();
  uint64_t lane_accesses() const { return m_lane_accesses; }

private:
  static constexpr uint32_t PAGE_MASK = (1u << GlobalMemory::PAGE_BITS) - 1;

  uint8_t* page(uint32_t addr) {
    const uint32_t n = addr >> GlobalMemory::PAGE_BITS;
    if (__builtin_expect(m_pages[n] != nullptr, 1))
      return m_pages[n];
    if (m_tried[n])
      return nullptr;
    m_tried[n] = 1;
    m_pages[n] = m_memory.dmi_page(n << GlobalMemory::PAGE_BITS);
    return m_pages[n];
  }
  /// Adds the access's segment to the distinct segments of this warp instruction.
  void record(uint32_t paddr) {
    ++m_lane_accesses;
    const uint32_t seg = paddr >> m_seg_shift;
    if (m_seg_count && m_segs[m_seg_count - 1] == seg)
      return; // the common coalesced case: same segment as the previous lane
    for (unsigned i = 0; i + 1 < m_seg_count; ++i)
      if (m_segs[i] == seg)
        return;
    if (m_seg_count < MAX_SEGMENTS)
      m_segs[m_seg_count++] = seg;
  }
  cpu::MemStatus slow(uint32_t addr, void* data, unsigned size, bool is_write);
  cpu::MemStatus stack_fault(uint32_t slot, uint32_t vaddr);

  static constexpr unsigned MAX_SEGMENTS = 32;
  GlobalMemory& m_memory;
  cpu::DecodeCache& m_dcache;
  uint32_t m_stack_base;
  uint32_t m_stack_region;
  uint32_t m_stack_bytes;
  uint32_t m_stack_low; // region offset where the stacks start
  uint32_t m_slots;
  unsigned m_seg_shift;
  std::vector<uint8_t*> m_pages;
  std::vector<uint8_t> m_tried;
  uint32_t m_segs[MAX_SEGMENTS] = {};
  unsigned m_seg_count = 0;
  uint64_t m_lane_accesses = 0;
  AccessError m_error;
};

} // namespace simt
