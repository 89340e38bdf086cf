// The hash-table cache against an independent reference model (per-set recency/arrival lists
// of line numbers instead of stamped ways), directed cases per policy, data and validation.

#include "models/grug_core/hash_cache.h"
#include "tests/grug_core/reference_cache.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

namespace {

using grug::HashCache;
using grug::HashCacheConfig;
using grug::Replacement;
using grug_test::ReferenceCache;

/// Drives the model with allocate-on-miss; returns the hit/miss sequence.
std::vector<bool> run_model(HashCache& cache, const std::vector<uint64_t>& addresses) {
  std::vector<bool> hits;
  std::vector<uint8_t> line(cache.line_bytes(), 0);
  for (uint64_t a : addresses) {
    const grug::HashCacheLookup r = cache.lookup(a);
    hits.push_back(r.hit);
    if (!r.hit)
      cache.fill(r.line_address, line.data());
  }
  return hits;
}

/// A hash-table-like stream: hot regions revisited (coherent rays) plus uniform noise, over a
/// table four times the cache size, 2-byte-entry aligned.
std::vector<uint64_t> address_stream(uint64_t base, uint64_t span, size_t n, uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<uint64_t> out;
  uint64_t hot = 0;
  for (size_t i = 0; i < n; ++i) {
    if (rng() % 64 == 0)
      hot = rng() % span;
    const uint64_t offset = rng() % 4 == 0 ? rng() % span : (hot + rng() % 4096) % span;
    out.push_back(base + (offset & ~uint64_t{1}));
  }
  return out;
}

struct Geometry {
  uint64_t size;
  uint32_t ways;
  uint32_t line;
};

TEST(HashCache, HitMissSequenceEqualsReferenceModel) {
  const Geometry geometries[] = {{64 * 1024, 2, 64},
                                 {64 * 1024, 4, 32},
                                 {16 * 1024, 1, 64},
                                 {8 * 1024, 8, 128},
                                 {4096, 64, 64} /* fully associative */,
                                 {1024, 2, 4}};
  const Replacement policies[] = {Replacement::LRU, Replacement::FIFO, Replacement::RANDOM};
  for (const Geometry& g : geometries) {
    for (Replacement p : policies) {
      HashCacheConfig config;
      config.size_bytes = g.size;
      config.ways = g.ways;
      config.line_bytes = g.line;
      config.replacement = p;
      config.seed = 12345;
      HashCache cache(config);
      ReferenceCache reference(g.size, g.ways, g.line, p, config.seed);
      const std::vector<uint64_t> stream = address_stream(0x90100000u, 4 * g.size, 200000, 77);
      const std::vector<bool> got = run_model(cache, stream);
      size_t hits = 0;
      for (size_t i = 0; i < stream.size(); ++i) {
        ASSERT_EQ(got[i], reference.access(stream[i]))
            << "access " << i << " address 0x" << std::hex << stream[i] << std::dec << " size "
            << g.size << " ways " << g.ways << " line " << g.line << " policy "
            << grug::replacement_name(p);
        hits += got[i];
      }
      EXPECT_EQ(cache.hits(), hits);
      EXPECT_EQ(cache.misses(), stream.size() - hits);
      EXPECT_EQ(cache.fills(), cache.misses());
      // Neither all hits nor all misses: the stream exercises replacement.
      EXPECT_GT(hits, stream.size() / 10);
      EXPECT_LT(hits, stream.size());
    }
  }
}

HashCache two_way(Replacement p, uint64_t size = 1024, uint32_t line = 64) {
  HashCacheConfig config;
  config.size_bytes = size;
  config.ways = 2;
  config.line_bytes = line;
  config.replacement = p;
  return HashCache(config);
}

TEST(HashCache, LruAndFifoDifferOnReuse) {
  // One set (8 sets of 64 B: stride 512 B maps to set 0). A, B, A, C: LRU evicts B, FIFO A.
  const uint64_t a = 0x1000;
  const uint64_t b = a + 512;
  const uint64_t c = a + 1024;
  const std::vector<uint8_t> line(64, 0);
  for (Replacement p : {Replacement::LRU, Replacement::FIFO}) {
    HashCache cache = two_way(p);
    EXPECT_EQ(cache.sets(), 8u);
    for (uint64_t x : {a, b}) {
      ASSERT_FALSE(cache.lookup(x).hit);
      cache.fill(cache.line_address_of(x), line.data());
    }
    EXPECT_TRUE(cache.lookup(a).hit);
    ASSERT_FALSE(cache.lookup(c).hit);
    const grug::HashCacheFill f = cache.fill(c, line.data());
    EXPECT_TRUE(f.evicted);
    EXPECT_EQ(f.victim_line_address, p == Replacement::LRU ? b : a);
    EXPECT_EQ(cache.contains(a), p == Replacement::LRU);
    EXPECT_EQ(cache.contains(b), p == Replacement::FIFO);
    EXPECT_EQ(cache.evictions(), 1u);
  }
}

TEST(HashCache, RandomIsDeterministicPerSeed) {
  const auto run = [](uint64_t seed) {
    HashCacheConfig config;
    config.size_bytes = 4096;
    config.ways = 4;
    config.replacement = Replacement::RANDOM;
    config.seed = seed;
    HashCache cache(config);
    return run_model(cache, address_stream(0, 64 * 1024, 20000, 3));
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(HashCache, HoldsLineDataAndLineAddress) {
  HashCache cache = two_way(Replacement::LRU, 1024, 32);
  std::vector<uint8_t> data(32);
  for (size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<uint8_t>(0xA0 + i);
  const grug::HashCacheLookup miss = cache.lookup(0x9000'0046);
  EXPECT_FALSE(miss.hit);
  EXPECT_EQ(miss.line_address, 0x9000'0040u);
  EXPECT_EQ(miss.line, nullptr);
  EXPECT_FALSE(cache.fill(miss.line_address, data.data()).evicted);
  const grug::HashCacheLookup hit = cache.lookup(0x9000'005E);
  ASSERT_TRUE(hit.hit);
  ASSERT_NE(hit.line, nullptr);
  EXPECT_EQ(hit.line[0x1E], 0xA0 + 0x1E);
  // Refilling a present line refreshes its data and allocates nothing.
  data[0] = 0x11;
  EXPECT_FALSE(cache.fill(0x9000'0040, data.data()).evicted);
  EXPECT_EQ(cache.fills(), 1u);
  EXPECT_EQ(cache.lookup(0x9000'0040).line[0], 0x11);
}

TEST(HashCache, InvalidateAllDropsLinesKeepsCounters) {
  HashCache cache = two_way(Replacement::LRU);
  const std::vector<uint8_t> line(64, 0);
  cache.lookup(0x40);
  cache.fill(0x40, line.data());
  EXPECT_TRUE(cache.lookup(0x40).hit);
  cache.invalidate_all();
  EXPECT_FALSE(cache.contains(0x40));
  EXPECT_FALSE(cache.lookup(0x40).hit);
  EXPECT_EQ(cache.hits(), 1u);
  EXPECT_EQ(cache.misses(), 2u);
  cache.reset_counters();
  EXPECT_EQ(cache.hits() + cache.misses() + cache.fills() + cache.evictions(), 0u);
}

TEST(HashCache, DefaultsMatchPaperTableII) {
  const HashCache cache{HashCacheConfig{}};
  EXPECT_EQ(cache.size_bytes(), 64u * 1024u);
  EXPECT_EQ(cache.ways(), 2u);
  EXPECT_EQ(cache.line_bytes(), 64u);
  EXPECT_EQ(cache.sets(), 512u);
  EXPECT_EQ(cache.replacement(), Replacement::LRU);
}

void expect_invalid(const HashCacheConfig& config, const std::string& needle) {
  try {
    HashCache cache(config);
    ADD_FAILURE() << "accepted, expected an error naming " << needle << " (" << cache.sets()
                  << " sets)";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(HashCache, RejectsBadGeometryNamingTheField) {
  HashCacheConfig c;
  c.line_bytes = 48;
  expect_invalid(c, "line_bytes");
  c = HashCacheConfig{};
  c.line_bytes = 2;
  expect_invalid(c, "line_bytes");
  c = HashCacheConfig{};
  c.ways = 0;
  expect_invalid(c, "ways");
  c = HashCacheConfig{};
  c.size_bytes = 1000;
  expect_invalid(c, "size_bytes");
  c = HashCacheConfig{};
  c.ways = 3; // 64 KiB / (3 * 64) is not an integer
  expect_invalid(c, "size_bytes");
  c = HashCacheConfig{};
  c.size_bytes = 3 * 2 * 64; // 3 sets
  expect_invalid(c, "sets");
  HashCache ok{HashCacheConfig{}};
  const std::vector<uint8_t> line(64, 0);
  EXPECT_THROW(ok.fill(0x41, line.data()), std::invalid_argument);
}

TEST(HashCache, ParsesPolicyNames) {
  EXPECT_EQ(grug::parse_replacement("lru"), Replacement::LRU);
  EXPECT_EQ(grug::parse_replacement("fifo"), Replacement::FIFO);
  EXPECT_EQ(grug::parse_replacement("random"), Replacement::RANDOM);
  EXPECT_THROW(grug::parse_replacement("plru"), std::invalid_argument);
  EXPECT_STREQ(grug::replacement_name(Replacement::FIFO), "fifo");
}

} // namespace
