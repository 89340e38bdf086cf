#pragma once
/// The lanes' memory path: per-lane stack translation (the private virtual stack range maps
/// lane-interleaved into local memory), the per-warp-instruction coalescer (one transaction
/// per distinct segment), and decode-cache coherence on stores. Two data paths:
///  - direct (functional mode, or timed without a timed memory): DMI pages, else the slow
///    path; each transaction's bytes are reported to GlobalMemory::account();
///  - bus (timed mode with GlobalMemory::timed_transactions()): a load transaction reads its
///    whole segment, a store transaction writes the span its lanes wrote (byte enables for the
///    holes), each one GlobalMemory::transaction() at the issuing core's cycle (plus one cycle
///    per earlier transaction of the instruction: the coalescer issues one per cycle).

#include "firmware/include/simt.h"
#include "models/cpu/decode_cache.h"
#include "models/cpu/memory_if.h"
#include "models/simt/global_memory.h"
#include "models/simt/simt_params.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace simt {

/// A lane's store that a translated run found the address and the DMI page of, for
/// LaneMemory::replay_store() (the emitted code writes these fields: keep the layout).
struct StagedStore {
  uint8_t* host;  ///< where the bytes go
  uint32_t paddr; ///< the physical address
  uint32_t value; ///< the value, its low bytes for a byte or halfword store
};
static_assert(sizeof(StagedStore) == 16, "translated code indexes StagedStore by lane * 16");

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

  /// The memory exec() sees for one lane of the current warp instruction. MAY_BUS: false
  /// where the caller knows the direct path is in use (functional mode: !bus()).
  template <bool MAY_BUS>
  struct LaneOf {
    LaneMemory& m;
    uint32_t slot;
    template <typename T>
    cpu::MemStatus load(uint32_t a, T& v) {
      uint32_t p;
      if (!m.translate(slot, a, p))
        return m.stack_fault(slot, a);
      if (MAY_BUS && __builtin_expect(m.m_bus, 0))
        return m.bus_load(p, &v, sizeof(T));
      m.record_load(p);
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
      // (Bus path: the decode cache hears of the store when its segment is written.)
      if (MAY_BUS && __builtin_expect(m.m_bus, 0))
        return m.bus_store(slot, p, &v, sizeof(T));
      m.record(p, sizeof(T));
      cpu::MemStatus st = cpu::MemStatus::OK;
      if (uint8_t* page = m.page(p))
        std::memcpy(page + (p & PAGE_MASK), &v, sizeof(T));
      else
        st = m.slow(p, &v, sizeof(T), true);
      // After the write: a store into decoded code re-decodes the words it wrote.
      m.m_dcache.on_store(p, sizeof(T));
      return st;
    }
  };
  using Lane = LaneOf<true>;
  using DirectLane = LaneOf<false>;

  /// Sends transactions through GlobalMemory::transaction() (timed mode with a timed memory).
  void set_bus(bool bus) { m_bus = bus; }
  /// Reports the direct path's bytes to GlobalMemory::account() (when it counts traffic).
  void set_accounting(bool account) { m_account = account; }
  bool bus() const { return m_bus; }
  /// Starts a warp instruction of kind `is_store` issued at kernel cycle `cycle`.
  void begin_insn(bool is_store, uint64_t cycle = 0) {
    m_seg_count = 0;
    m_last_seg = NO_SEGMENT;
    m_is_store = is_store;
    m_store_failed = false;
    m_cycle = cycle;
    m_done = cycle;
  }
  /// Ends it: writes the buffered stores (bus path) or reports the bytes moved (direct path);
  /// returns the transactions the coalescer issued (distinct segments). When a store
  /// transaction failed, store_failed() is true and failed_slot() the first slot that wrote it.
  unsigned end_insn() {
    if (m_seg_count) {
      if (m_bus) {
        if (m_is_store)
          write_segments();
      } else if (m_account) {
        account_segments();
      }
    }
    return m_seg_count;
  }
  bool store_failed() const { return m_store_failed; }
  uint32_t failed_slot() const { return m_failed_slot; }
  /// Bus path: the cycle the last transaction of the instruction completed (its issue cycle
  /// when it had none).
  uint64_t done_cycle() const { return m_done; }
  /// Reads an instruction word for the decode cache (no translation, not coalesced).
  bool fetch(uint32_t addr, uint32_t& word);
  /// Why the last access failed.
  const std::string& error() const { return m_error.text; }
  bool bus_error() const { return m_error.bus_error; }
  /// Forgets every DMI page (after an invalidation).
  void invalidate();
  uint64_t lane_accesses() const { return m_lane_accesses; }

  /// What translated runs compile in (RunTranslator): the stack translation, the segment and
  /// the DMI pages (indexed by physical address >> GlobalMemory::PAGE_BITS; nullptr entries
  /// are not mapped directly).
  struct Layout {
    uint32_t stack_base;
    uint32_t stack_region;
    uint32_t stack_low;
    uint32_t slots;
    unsigned seg_shift;
    uint8_t* const* pages;
  };
  Layout layout() const {
    return {m_stack_base, m_stack_region, m_stack_low, m_slots, m_seg_shift, m_pages.data()};
  }
  /// One load warp instruction of a translated run, counted as the direct path counts it:
  /// `segs[i]` is the segment (physical address >> the segment shift) that lane i read, for
  /// `n` lanes in lane order; returns its transactions (as end_insn()).
  unsigned replay_load(const uint32_t* segs, unsigned n) {
    m_lane_accesses += n;
    uint32_t differ = 0;
    for (unsigned i = 1; i < n; ++i)
      differ |= segs[i] ^ segs[0];
    if (__builtin_expect(!differ, 1)) {
      // One segment (a shared word, or one offset of the lanes' stacks): one transaction, as
      // begin_insn(), record_load() per lane and end_insn() count it.
      if (m_account)
        m_memory.account(segs[0] << m_seg_shift, m_seg_bytes, true);
      return 1;
    }
    begin_insn(false);
    for (unsigned i = 0; i < n; ++i)
      if (segs[i] != m_last_seg)
        add_load_segment(segs[i]);
    return end_insn();
  }
  /// One store warp instruction of a translated run, `size` bytes per lane, done as the direct
  /// path does it (DirectLane::store()) lane after lane: the coalescer's record, the write, the
  /// decode cache told; returns its transactions (as end_insn()).
  unsigned replay_store(const StagedStore* s, unsigned n, unsigned size) {
    begin_insn(true);
    for (unsigned i = 0; i < n; ++i) {
      record(s[i].paddr, size);
      std::memcpy(s[i].host, &s[i].value, size); // (little-endian: the low bytes)
      m_dcache.on_store(s[i].paddr, size);
    }
    return end_insn();
  }
  uint32_t segment_bytes() const { return m_seg_bytes; }

private:
  static constexpr uint32_t PAGE_MASK = (1u << GlobalMemory::PAGE_BITS) - 1;
  static constexpr unsigned MAX_SEGMENTS = 32;
  static constexpr uint32_t NO_SEGMENT = ~0u; // (a segment number is at most 2^30 - 1)

  /// A distinct segment of the current instruction: for stores the span written.
  struct Segment {
    uint32_t seg;
    uint32_t lo; // byte offsets within the segment, [lo, hi)
    uint32_t hi;
    uint32_t slot; // first thread slot that touched it
  };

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
  /// Adds a load to the distinct segments of this warp instruction (a load transaction reads
  /// its whole segment: the span is not tracked).
  void record_load(uint32_t paddr) {
    ++m_lane_accesses;
    const uint32_t seg = paddr >> m_seg_shift;
    if (seg != m_last_seg) // the common coalesced case: the previous lane's segment
      add_load_segment(seg);
  }
  void add_load_segment(uint32_t seg) {
    m_last_seg = seg;
    if (find(seg) || m_seg_count == MAX_SEGMENTS)
      return;
    m_segs[m_seg_count++] = {seg, 0, m_seg_bytes, 0};
  }
  /// Adds the access to the distinct segments of this warp instruction.
  void record(uint32_t paddr, uint32_t size) {
    ++m_lane_accesses;
    const uint32_t seg = paddr >> m_seg_shift;
    const uint32_t lo = paddr & (m_seg_bytes - 1);
    Segment* s = find(seg);
    if (!s) {
      if (m_seg_count == MAX_SEGMENTS)
        return;
      s = &m_segs[m_seg_count++];
      *s = {seg, lo, lo + size, 0};
      return;
    }
    s->lo = std::min(s->lo, lo);
    s->hi = std::max(s->hi, lo + size);
  }
  Segment* find(uint32_t seg) {
    if (m_seg_count && m_segs[m_seg_count - 1].seg == seg)
      return &m_segs[m_seg_count - 1]; // the common coalesced case: the previous lane's
    for (unsigned i = 0; i + 1 < m_seg_count; ++i)
      if (m_segs[i].seg == seg)
        return &m_segs[i];
    return nullptr;
  }
  void account_segments();
  void write_segments();
  cpu::MemStatus bus_load(uint32_t paddr, void* data, unsigned size);
  /// bus_load() of a lane whose segment is not read yet (`s` nullptr: its transaction) or was
  /// refused (registers, the end of a region: the lane's own access). Out of line, so that a
  /// lane whose segment is already read needs no stack frame.
  __attribute__((noinline)) cpu::MemStatus bus_load_transaction(uint32_t paddr, void* data,
                                                                unsigned size, Segment* s);
  cpu::MemStatus bus_store(uint32_t slot, uint32_t paddr, const void* data, unsigned size);
  cpu::MemStatus slow(uint32_t addr, void* data, unsigned size, bool is_write);
  cpu::MemStatus stack_fault(uint32_t slot, uint32_t vaddr);

  GlobalMemory& m_memory;
  cpu::DecodeCache& m_dcache;
  uint32_t m_stack_base;
  uint32_t m_stack_region;
  uint32_t m_stack_bytes;
  uint32_t m_stack_low; // region offset where the stacks start
  uint32_t m_slots;
  unsigned m_seg_shift;
  uint32_t m_seg_bytes;
  bool m_bus = false;
  bool m_account = true;
  bool m_is_store = false;
  bool m_store_failed = false;
  uint32_t m_failed_slot = 0;
  uint64_t m_cycle = 0;
  uint64_t m_done = 0;
  std::vector<uint8_t*> m_pages;
  std::vector<uint8_t> m_tried;
  Segment m_segs[MAX_SEGMENTS] = {};
  unsigned m_seg_count = 0;
  uint32_t m_last_seg = NO_SEGMENT;  // direct-path loads: the segment the last lane read
  std::vector<uint8_t> m_seg_data;   // bus path: MAX_SEGMENTS x segment_bytes
  std::vector<uint8_t> m_seg_enable; // bus path, stores: bytes written (0xff) per segment
  std::vector<uint8_t> m_seg_ok;     // bus path, loads: the segment read succeeded
  uint64_t m_lane_accesses = 0;
  AccessError m_error;

  template <bool>
  friend struct LaneOf;
};

} // namespace simt
