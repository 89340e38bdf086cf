#pragma once

// The GrUG hash-table cache, functional and timing-independent: set-associative, physically
// addressed, read-only (the unit never writes the hash table), holding the line data. The
// owner (the TLM device) decides what a miss costs; this class says hit or miss, which line to
// fetch, and which line a fill evicts.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace grug {

enum class Replacement { LRU, FIFO, RANDOM };

/// Parses "lru", "fifo" or "random"; throws std::invalid_argument naming the text otherwise.
Replacement parse_replacement(const std::string& name);
const char* replacement_name(Replacement replacement);

struct HashCacheConfig {
  uint64_t size_bytes = 64 * 1024; ///< paper Table II: 64 KB
  uint32_t ways = 2;               ///< paper Table II: 2-way set associative
  /// Not given by the paper: 64 B, one DRAM burst of the platform's 8-byte memory modules,
  /// 32 two-byte or 16 four-byte hash entries.
  uint32_t line_bytes = 64;
  Replacement replacement = Replacement::LRU;
  uint64_t seed = 1; ///< seed of the RANDOM policy's xorshift generator
};

/// Outcome of a lookup. `line` points at the cached line's bytes on a hit; it stays valid until
/// the next fill() or invalidate_all().
struct HashCacheLookup {
  bool hit;
  uint64_t line_address; ///< address of the line that holds (or must be fetched for) the byte
  const uint8_t* line;   ///< nullptr on a miss
};

/// Outcome of a fill: whether a valid line was evicted and which.
struct HashCacheFill {
  bool evicted;
  uint64_t victim_line_address;
};

class HashCache {
public:
  /// Validates the geometry: line_bytes a power of two in 4..4096, ways >= 1, size a multiple of
  /// ways * line_bytes giving a power-of-two set count. Throws std::invalid_argument naming the
  /// offending field.
  explicit HashCache(const HashCacheConfig& config);

  /// Looks up the line holding `address`; counts a hit or a miss; a hit updates LRU state.
  HashCacheLookup lookup(uint64_t address);
  /// Whether the line holding `address` is present, without counting or touching LRU state.
  bool contains(uint64_t address) const;
  /// Installs the line at `line_address` (line-aligned) with `line_bytes()` bytes of `data`. An
  /// invalid way is used first, else the policy's victim. Filling a present line refreshes its
  /// data only (a second miss to a line already in flight). Throws std::invalid_argument if
  /// `line_address` is not line-aligned.
  HashCacheFill fill(uint64_t line_address, const uint8_t* data);
  /// Drops every line (the invalidate control bit); counters are kept.
  void invalidate_all();
  /// Zeroes hits, misses, fills and evictions.
  void reset_counters();

  uint64_t line_address_of(uint64_t address) const { return address & ~m_line_mask; }
  uint32_t line_bytes() const { return m_config.line_bytes; }
  uint32_t ways() const { return m_config.ways; }
  uint32_t sets() const { return m_sets; }
  uint64_t size_bytes() const { return m_config.size_bytes; }
  Replacement replacement() const { return m_config.replacement; }

  uint64_t hits() const { return m_hits; }
  uint64_t misses() const { return m_misses; }
  uint64_t fills() const { return m_fills; }
  uint64_t evictions() const { return m_evictions; }

private:
  struct Way {
    bool valid = false;
    uint64_t tag = 0;
    uint64_t stamp = 0; ///< LRU: last use; FIFO: fill time
  };

  uint32_t set_of(uint64_t address) const;
  uint64_t tag_of(uint64_t address) const;
  int find_way(uint32_t set, uint64_t tag) const;
  uint32_t choose_victim(uint32_t set);
  uint64_t next_random();

  HashCacheConfig m_config;
  uint32_t m_sets = 0;
  uint64_t m_line_mask = 0;
  unsigned m_line_shift = 0;
  unsigned m_set_shift = 0;
  std::vector<Way> m_ways;     ///< sets * ways, set-major
  std::vector<uint8_t> m_data; ///< sets * ways * line_bytes
  uint64_t m_clock = 0;        ///< stamp source for LRU and FIFO
  uint64_t m_random_state = 0;
  uint64_t m_hits = 0;
  uint64_t m_misses = 0;
  uint64_t m_fills = 0;
  uint64_t m_evictions = 0;
};

} // namespace grug
