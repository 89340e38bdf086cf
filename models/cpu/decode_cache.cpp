#include "models/cpu/decode_cache.h"

#include <stdexcept>

namespace cpu {

DecodeCache::DecodeCache(uint32_t base, uint32_t size, FetchFn fetch)
    : m_base(base), m_size(size), m_fetch(std::move(fetch)), m_pages(size >> PAGE_BITS) {
  if ((base | size) & (PAGE_SIZE - 1))
    throw std::invalid_argument("DecodeCache: base and size must be multiples of 4 KiB");
}

void DecodeCache::clear() {
  for (auto& p : m_pages)
    p.reset();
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
  return m_pages[page].get();
}

void DecodeCache::refresh(uint32_t addr, unsigned size) {
  for (uint32_t a = addr; a < addr + size; a += 4) {
    const uint32_t off = a - m_base;
    if (off >= m_size || !m_pages[off >> PAGE_BITS])
      continue;
    Decoded& d = m_pages[off >> PAGE_BITS][(off & (PAGE_SIZE - 1)) >> 2];
    uint32_t word = 0;
    if (m_fetch(a, word)) {
      d = decode(word);
    } else {
      d = Decoded{};
      d.flags = DECODED_FETCH_FAULT;
    }
  }
}

} // namespace cpu
