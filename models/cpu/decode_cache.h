#pragma once
/// Predecoded instruction cache: every 4 KiB code page is decoded once, on first execution,
/// into an array of Decoded indexed by pc; stores into a decoded page re-decode the words
/// they touch, so self-modifying code and loaders stay coherent without fence.i. One cache
/// can serve many harts or SIMT lanes: they all execute the same Decoded objects.

#include "models/cpu/isa.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace cpu {

class DecodeCache {
public:
  static constexpr unsigned PAGE_BITS = 12;
  static constexpr uint32_t PAGE_SIZE = 1u << PAGE_BITS;
  /// Reads one instruction word; false when the address cannot be fetched.
  using FetchFn = std::function<bool(uint32_t addr, uint32_t& word)>;

  /// Covers code in [base, base + size); base and size are multiples of PAGE_SIZE.
  DecodeCache(uint32_t base, uint32_t size, FetchFn fetch);

  /// The decoded instruction at a 4-byte aligned `pc`, or nullptr outside the covered range.
  const Decoded* lookup(uint32_t pc) {
    const uint32_t off = pc - m_base;
    if (off >= m_size)
      return nullptr;
    Decoded* page = m_pages[off >> PAGE_BITS].get();
    if (!page)
      page = fill(off >> PAGE_BITS);
    return page + ((off & (PAGE_SIZE - 1)) >> 2);
  }
  /// The decoded page holding `pc` (index it with (pc % PAGE_SIZE) / 4), or nullptr outside
  /// the covered range. Stays valid until clear(); stores re-decode its entries in place.
  const Decoded* page(uint32_t pc) {
    const uint32_t off = pc - m_base;
    if (off >= m_size)
      return nullptr;
    Decoded* p = m_pages[off >> PAGE_BITS].get();
    return p ? p : fill(off >> PAGE_BITS);
  }
  /// The longest sequential run counted (a longer one reads as several).
  static constexpr uint32_t MAX_RUN = 255;
  /// The sequential run at `pc`, whose page lookup() or page() has decoded: how many words
  /// from pc on, within its page, continue at the next word and touch no CSR state (no
  /// branch, jump, system, CSR or custom instruction, no fetch fault), at most MAX_RUN; 0 when
  /// pc's is not one. A store into the run's words shortens it at once. The decoded entry
  /// holds it too (Decoded::run).
  uint32_t sequential_run(uint32_t pc) const {
    const uint32_t off = pc - m_base;
    return m_pages[off >> PAGE_BITS][(off & (PAGE_SIZE - 1)) >> 2].run;
  }
  /// To be called after every store of `size` bytes at `addr` (cheap when not code).
  void on_store(uint32_t addr, unsigned size) {
    const uint32_t off = addr - m_base;
    if (off < m_size && m_pages[off >> PAGE_BITS])
      refresh(addr & ~3u, size);
  }
  /// Whether the page holding `addr` has been decoded (a code page).
  bool is_code(uint32_t addr) const {
    const uint32_t off = addr - m_base;
    return off < m_size && m_pages[off >> PAGE_BITS];
  }
  /// Forgets every decoded page (e.g. after a DMI invalidation or a reload).
  void clear();
  uint32_t base() const { return m_base; }
  uint32_t size() const { return m_size; }
  uint64_t pages_decoded() const { return m_pages_decoded; }
  /// Counts the stores that changed a decoded word, and the clear()s: what was derived from
  /// the decoded words (translated code) is stale when it changed.
  uint64_t code_writes() const { return m_code_writes; }

private:
  Decoded* fill(uint32_t page);
  void refresh(uint32_t addr, unsigned size);
  /// Recomputes the sequential runs of `page` from word `last` down: all of them, or (after
  /// word `last` changed) down to the first one that keeps its length.
  void update_runs(uint32_t page, uint32_t last, bool all);

  uint32_t m_base;
  uint32_t m_size;
  FetchFn m_fetch;
  std::vector<std::unique_ptr<Decoded[]>> m_pages;
  uint64_t m_pages_decoded = 0;
  uint64_t m_code_writes = 0;
};

} // namespace cpu
