#include "models/cpu/decode_cache.h"

#include <algorithm>
#include <stdexcept>

namespace cpu {

namespace {

/// Whether `d` continues at the next word without touching CSR state (sequential_run()).
bool sequential(const Decoded& d) {
  if (d.flags & DECODED_FETCH_FAULT)
    return false;
  switch (insn_info(d.op).timing) {
  case TimingClass::BRANCH:
  case TimingClass::JUMP:
  case TimingClass::SYSTEM:
  case TimingClass::CSR:
  case TimingClass::CUSTOM:
    return false;
  default:
    return true;
  }
}

constexpr uint32_t WORDS = DecodeCache::PAGE_SIZE / 4;

} // namespace

DecodeCache::DecodeCache(uint32_t base, uint32_t size, FetchFn fetch)
    : m_base(base), m_size(size), m_fetch(std::move(fetch)), m_pages(size >> PAGE_BITS) {
  if ((base | size) & (PAGE_SIZE - 1))
    throw std::invalid_argument("DecodeCache: base and size must be multiples of 4 KiB");
}

void DecodeCache::clear() {
  for (auto& p : m_pages)
    p.reset();
  ++m_code_writes;
}

void DecodeCache::update_runs(uint32_t page, uint32_t last, bool all) {
  Decoded* d = m_pages[page].get();
  for (uint32_t i = last + 1; i-- > 0;) {
    const uint32_t next = i + 1 < WORDS ? d[i + 1].run : 0;
    const auto n = static_cast<uint8_t>(sequential(d[i]) ? std::min(next + 1, MAX_RUN) : 0);
    if (!all && i < last && n == d[i].run)
      return; // the runs before word i do not change either (each is its successor's + 1,
              // at most MAX_RUN)
    d[i].run = n;
  }
}

Decoded* DecodeCache::fill(uint32_t page) {
  auto decoded = std::make_unique<Decoded[]>(PAGE_SIZE / 4);
  const uint32_t addr = m_base + (page << PAGE_BITS);
  for (uint32_t i = 0; i < PAGE_SIZE / 4; ++i) {
    uint32_t word = 0;
    if (m_fetch(addr + 4 * i, word)) {
      decoded[i] = decode(word);
    } else {
      decoded[i] = Decoded{};
      decoded[i].flags = DECODED_FETCH_FAULT;
    }
  }
  ++m_pages_decoded;
  m_pages[page] = std::move(decoded);
  update_runs(page, WORDS - 1, true);
  return m_pages[page].get();
}

void DecodeCache::refresh(uint32_t addr, unsigned size) {
  for (uint32_t a = addr; a < addr + size; a += 4) {
    const uint32_t off = a - m_base;
    if (off >= m_size || !m_pages[off >> PAGE_BITS])
      continue;
    Decoded& d = m_pages[off >> PAGE_BITS][(off & (PAGE_SIZE - 1)) >> 2];
    const uint32_t old_raw = d.raw, old_flags = d.flags;
    uint32_t word = 0;
    if (m_fetch(a, word)) {
      d = decode(word);
    } else {
      d = Decoded{};
      d.flags = DECODED_FETCH_FAULT;
    }
    if (d.raw != old_raw || d.flags != old_flags)
      ++m_code_writes; // (a store of the same word, or into data that shares a code page: not)
    update_runs(off >> PAGE_BITS, (off & (PAGE_SIZE - 1)) >> 2, false);
  }
}

} // namespace cpu
