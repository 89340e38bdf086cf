#include "models/grug_core/hash_cache.h"

#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace grug {

namespace {

bool is_power_of_two(uint64_t v) {
  return v != 0 && (v & (v - 1)) == 0;
}

unsigned log2_exact(uint64_t v) {
  unsigned n = 0;
  while (v > 1) {
    v >>= 1;
    ++n;
  }
  return n;
}

std::string hex(uint64_t v) {
  char text[24];
  std::snprintf(text, sizeof text, "0x%llx", static_cast<unsigned long long>(v));
  return text;
}

[[noreturn]] void bad_config(const std::string& what) {
  throw std::invalid_argument("grug::HashCache: " + what);
}

} // namespace

Replacement parse_replacement(const std::string& name) {
  if (name == "lru")
    return Replacement::LRU;
  if (name == "fifo")
    return Replacement::FIFO;
  if (name == "random")
    return Replacement::RANDOM;
  throw std::invalid_argument("grug::parse_replacement: '" + name +
                              "' is not a replacement policy (lru, fifo, random)");
}

const char* replacement_name(Replacement replacement) {
  switch (replacement) {
  case Replacement::LRU:
    return "lru";
  case Replacement::FIFO:
    return "fifo";
  case Replacement::RANDOM:
    return "random";
  }
  return "unknown";
}

HashCache::HashCache(const HashCacheConfig& config) : m_config(config) {
  const uint64_t line = config.line_bytes;
  if (!is_power_of_two(line) || line < 4 || line > 4096)
    bad_config("line_bytes " + std::to_string(line) + " must be a power of two in 4..4096");
  if (config.ways == 0)
    bad_config("ways must be at least 1");
  const uint64_t way_bytes = uint64_t{config.ways} * line;
  if (config.size_bytes == 0 || config.size_bytes % way_bytes != 0)
    bad_config("size_bytes " + std::to_string(config.size_bytes) +
               " must be a non-zero multiple of ways * line_bytes = " + std::to_string(way_bytes));
  const uint64_t sets = config.size_bytes / way_bytes;
  if (!is_power_of_two(sets) || sets > (uint64_t{1} << 24))
    bad_config("size_bytes / (ways * line_bytes) = " + std::to_string(sets) +
               " sets must be a power of two up to 2^24");
  m_sets = static_cast<uint32_t>(sets);
  m_line_shift = log2_exact(line);
  m_line_mask = line - 1;
  m_set_shift = log2_exact(sets);
  m_ways.resize(static_cast<size_t>(sets) * config.ways);
  m_data.resize(static_cast<size_t>(config.size_bytes));
  // xorshift64 needs a non-zero state; the seed is mixed so that seeds 0 and 1 differ.
  m_random_state = (config.seed ^ 0x9E3779B97F4A7C15ull) | 1u;
}

uint32_t HashCache::set_of(uint64_t address) const {
  return static_cast<uint32_t>((address >> m_line_shift) & (m_sets - 1u));
}

uint64_t HashCache::tag_of(uint64_t address) const {
  return address >> (m_line_shift + m_set_shift);
}

int HashCache::find_way(uint32_t set, uint64_t tag) const {
  const Way* ways = &m_ways[static_cast<size_t>(set) * m_config.ways];
  for (uint32_t w = 0; w < m_config.ways; ++w)
    if (ways[w].valid && ways[w].tag == tag)
      return static_cast<int>(w);
  return -1;
}

HashCacheLookup HashCache::lookup(uint64_t address) {
  const uint32_t set = set_of(address);
  const int way = find_way(set, tag_of(address));
  if (way < 0) {
    ++m_misses;
    return HashCacheLookup{false, line_address_of(address), nullptr};
  }
  ++m_hits;
  const size_t slot = static_cast<size_t>(set) * m_config.ways + static_cast<size_t>(way);
  if (m_config.replacement == Replacement::LRU)
    m_ways[slot].stamp = ++m_clock;
  return HashCacheLookup{true, line_address_of(address), &m_data[slot * m_config.line_bytes]};
}

bool HashCache::contains(uint64_t address) const {
  return find_way(set_of(address), tag_of(address)) >= 0;
}

uint64_t HashCache::next_random() {
  m_random_state ^= m_random_state << 13;
  m_random_state ^= m_random_state >> 7;
  m_random_state ^= m_random_state << 17;
  return m_random_state;
}

uint32_t HashCache::choose_victim(uint32_t set) {
  const Way* ways = &m_ways[static_cast<size_t>(set) * m_config.ways];
  for (uint32_t w = 0; w < m_config.ways; ++w)
    if (!ways[w].valid)
      return w;
  if (m_config.replacement == Replacement::RANDOM)
    return static_cast<uint32_t>(next_random() % m_config.ways);
  // LRU and FIFO: the oldest stamp (last use, respectively fill time).
  uint32_t victim = 0;
  for (uint32_t w = 1; w < m_config.ways; ++w)
    if (ways[w].stamp < ways[victim].stamp)
      victim = w;
  return victim;
}

HashCacheFill HashCache::fill(uint64_t line_address, const uint8_t* data) {
  if ((line_address & m_line_mask) != 0)
    bad_config("fill address " + hex(line_address) + " is not aligned to the " +
               std::to_string(m_config.line_bytes) + "-byte line");
  const uint32_t set = set_of(line_address);
  const uint64_t tag = tag_of(line_address);
  HashCacheFill result{false, 0};
  int way = find_way(set, tag);
  if (way < 0) {
    way = static_cast<int>(choose_victim(set));
    Way& victim = m_ways[static_cast<size_t>(set) * m_config.ways + static_cast<size_t>(way)];
    if (victim.valid) {
      result.evicted = true;
      result.victim_line_address = ((victim.tag << m_set_shift) | set) << m_line_shift;
      ++m_evictions;
    }
    victim.valid = true;
    victim.tag = tag;
    victim.stamp = ++m_clock;
    ++m_fills;
  }
  const size_t slot = static_cast<size_t>(set) * m_config.ways + static_cast<size_t>(way);
  std::memcpy(&m_data[slot * m_config.line_bytes], data, m_config.line_bytes);
  return result;
}

void HashCache::invalidate_all() {
  for (Way& way : m_ways)
    way = Way{};
}

void HashCache::reset_counters() {
  m_hits = 0;
  m_misses = 0;
  m_fills = 0;
  m_evictions = 0;
}

} // namespace grug
