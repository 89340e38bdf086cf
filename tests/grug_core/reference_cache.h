#pragma once

// Independent reference for the GrUG hash-table cache (models/grug_core/hash_cache.h): per-set
// lists of line numbers instead of stamped ways. Shared by the cache and device tests.

#include "models/grug_core/hash_cache.h"

#include <algorithm>
#include <cstdint>
#include <list>
#include <vector>

namespace grug_test {

using grug::Replacement;

/// Reference: each set is a list of line numbers. LRU keeps it most-recent-first and evicts the
/// back; FIFO keeps arrival order; RANDOM keeps way slots and draws the same xorshift sequence
/// the hardware uses when a full set must evict.
class ReferenceCache {
public:
  ReferenceCache(uint64_t size, uint32_t ways, uint32_t line, Replacement policy, uint64_t seed)
      : m_ways(ways), m_line(line), m_sets(size / (uint64_t{ways} * line)), m_policy(policy),
        m_lists(m_sets), m_slots(m_sets, std::vector<int64_t>(ways, -1)),
        m_state((seed ^ 0x9E3779B97F4A7C15ull) | 1u) {}

  /// Access with allocate-on-miss; true on a hit.
  bool access(uint64_t address) {
    const uint64_t line = address / m_line;
    const uint64_t set = line % m_sets;
    if (m_policy == Replacement::RANDOM) {
      std::vector<int64_t>& slots = m_slots[set];
      if (std::find(slots.begin(), slots.end(), static_cast<int64_t>(line)) != slots.end())
        return true;
      auto empty = std::find(slots.begin(), slots.end(), -1);
      if (empty != slots.end()) {
        *empty = static_cast<int64_t>(line);
      } else {
        m_state ^= m_state << 13;
        m_state ^= m_state >> 7;
        m_state ^= m_state << 17;
        slots[m_state % m_ways] = static_cast<int64_t>(line);
      }
      return false;
    }
    std::list<uint64_t>& order = m_lists[set];
    auto it = std::find(order.begin(), order.end(), line);
    if (it != order.end()) {
      if (m_policy == Replacement::LRU)
        order.splice(order.begin(), order, it);
      return true;
    }
    if (order.size() == m_ways)
      order.pop_back();
    order.push_front(line);
    return false;
  }

private:
  uint32_t m_ways;
  uint32_t m_line;
  uint64_t m_sets;
  Replacement m_policy;
  std::vector<std::list<uint64_t>> m_lists;
  std::vector<std::vector<int64_t>> m_slots;
  uint64_t m_state;
};

} // namespace grug_test
